// Spectrum parameter conversion: rgb/xyz/blackbody/spectrum (inline, .spd
// files, named), pbrt-v3's FromSampled normalisation, file errors.
#include <doctest/doctest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "spectrum/spectrum_conversion.h"

using namespace lsc;
namespace fs = std::filesystem;

namespace {

Param NumParam(ParamType t, const std::string &typeName, const std::string &name, std::vector<double> v) {
  Param p;
  p.type = t;
  p.typeName = typeName;
  p.name = name;
  p.numbers = std::move(v);
  return p;
}
Param StrParam(const std::string &name, const std::string &s) {
  Param p;
  p.type = ParamType::Spectrum;
  p.typeName = "spectrum";
  p.name = name;
  p.strings = {s};
  return p;
}

bool Convert(const Param &p, Spectrum *out, std::string *err, const std::string &dir = "") {
  ParamSet ps;
  ps.Add(p);
  return ParamSpectrum(ps, p.name, out, dir, err);
}

// pbrt-v3's FromSampled scales by (830 - 360) / (Y integral * 471 samples):
// a spectrum whose y-bar-weighted sum equals the integral gets Y = 470/471.
constexpr double kRiemann = 470.0 / 471.0;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("lsc_spectrum_test_" + std::to_string(::getpid()));
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string Write(const std::string &name, const std::string &text) const {
    std::ofstream(path / name) << text;
    return (path / name).string();
  }
};

}  // namespace

TEST_CASE("spectrum: rgb and color are taken as is, xyz converted to linear sRGB") {
  Spectrum s;
  std::string err;
  REQUIRE(Convert(NumParam(ParamType::RGB, "color", "Kd", {0.1, 0.2, 0.3}), &s, &err));
  CHECK(s == Spectrum(0.1f, 0.2f, 0.3f));
  // D65 white point -> (1, 1, 1).
  REQUIRE(Convert(NumParam(ParamType::XYZ, "xyz", "L", {0.95047, 1.0, 1.08883}), &s, &err));
  CHECK(s.r == doctest::Approx(1.0).epsilon(2e-3));
  CHECK(s.g == doctest::Approx(1.0).epsilon(2e-3));
  CHECK(s.b == doctest::Approx(1.0).epsilon(2e-3));
  // Round trip through RGBToXYZ.
  float xyz[3];
  RGBToXYZ(Spectrum(0.3f, 0.5f, 0.7f), xyz);
  Spectrum back = XYZToRGB(xyz[0], xyz[1], xyz[2]);
  CHECK(back.r == doctest::Approx(0.3).epsilon(1e-3));
  CHECK(back.b == doctest::Approx(0.7).epsilon(1e-3));
  CHECK_FALSE(Convert(NumParam(ParamType::RGB, "rgb", "Kd", {0.1, 0.2}), &s, &err));
  CHECK(err.find("expected 3 values") != std::string::npos);
}

TEST_CASE("spectrum: missing parameter is not an error") {
  ParamSet ps;
  Spectrum s(7.f);
  std::string err = "x";
  CHECK_FALSE(ParamSpectrum(ps, "Kd", &s, "", &err));
  CHECK(err.empty());
  CHECK(s == Spectrum(7.f));
}

TEST_CASE("spectrum: equal-energy spectrum follows pbrt-v3's FromSampled normalisation") {
  Spectrum s;
  std::string err;
  REQUIRE(Convert(NumParam(ParamType::Spectrum, "spectrum", "Kd", {300, 1, 900, 1}), &s, &err));
  CHECK(s.Luminance() == doctest::Approx(kRiemann).epsilon(2e-4));
  // Illuminant E is not the sRGB white: red > green > blue, as pbrt-v3 gives.
  CHECK(s.r > s.g);
  CHECK(s.g > s.b);
  // Order of pairs does not matter (sorted as pbrt-v3 does); scale is linear.
  Spectrum a, b;
  REQUIRE(Convert(NumParam(ParamType::Spectrum, "spectrum", "Kd", {400, 0.2, 700, 0.8, 550, 0.5}), &a, &err));
  REQUIRE(Convert(NumParam(ParamType::Spectrum, "spectrum", "Kd", {550, 1.0, 400, 0.4, 700, 1.6}), &b, &err));
  CHECK(b.r == doctest::Approx(2 * a.r));
  CHECK(b.b == doctest::Approx(2 * a.b));
  CHECK_FALSE(Convert(NumParam(ParamType::Spectrum, "spectrum", "Kd", {400, 0.2, 700}), &s, &err));
  CHECK(err.find("odd number") != std::string::npos);
  CHECK_FALSE(Convert(NumParam(ParamType::Spectrum, "spectrum", "Kd", {-400, 0.2}), &s, &err));
}

TEST_CASE("spectrum: blackbody is Planck normalised to a peak of 1, times scale") {
  Spectrum w = BlackbodyNormalized(6500);
  float mx = w.MaxComponent(), mn = std::min(w.r, std::min(w.g, w.b));
  CHECK(mn / mx > 0.9f);  // near white
  CHECK(mx < 1.f);
  Spectrum warm = BlackbodyNormalized(2700);
  CHECK(warm.r > warm.g);
  CHECK(warm.g > warm.b);
  Spectrum hot = BlackbodyNormalized(12000);
  CHECK(hot.b > hot.r);
  CHECK(BlackbodyNormalized(0).IsBlack());
  CHECK(BlackbodyNormalized(-5).IsBlack());

  // Peak normalisation: 5000 K peaks at 579.6 nm, inside the sampled range.
  ParamSet ps;
  ps.Add(NumParam(ParamType::Blackbody, "blackbody", "L", {5000, 1}));
  std::vector<float> lambda, values;
  std::string err;
  REQUIRE(ParamSpectrumSamples(ps, "L", &lambda, &values, "", &err));
  float peak = *std::max_element(values.begin(), values.end());
  CHECK(peak == doctest::Approx(1.0).epsilon(1e-4));
  size_t at = size_t(std::max_element(values.begin(), values.end()) - values.begin());
  CHECK(lambda[at] == doctest::Approx(2.8977721e6 / 5000).epsilon(2e-3));

  Spectrum s1, s3;
  REQUIRE(Convert(NumParam(ParamType::Blackbody, "blackbody", "L", {5000, 1}), &s1, &err));
  REQUIRE(Convert(NumParam(ParamType::Blackbody, "blackbody", "L", {5000, 3}), &s3, &err));
  CHECK(s3.g == doctest::Approx(3 * s1.g));
  // Luminance of the peak-normalised spectrum: below 1 (it is 1 only at the peak).
  CHECK(s1.Luminance() > 0.7f);
  CHECK(s1.Luminance() < 1.f);
  CHECK_FALSE(Convert(NumParam(ParamType::Blackbody, "blackbody", "L", {5000}), &s1, &err));
  CHECK(err.find("pairs") != std::string::npos);
}

TEST_CASE("spectrum: named spectra") {
  std::vector<float> l, v;
  REQUIRE(GetNamedSpectrum("stdillum-D65", &l, &v));
  Spectrum d65 = SpectrumFromSampled(l, v);
  CHECK(d65.r == doctest::Approx(1.0).epsilon(0.01));
  CHECK(d65.g == doctest::Approx(1.0).epsilon(0.01));
  CHECK(d65.b == doctest::Approx(1.0).epsilon(0.01));

  // Copper: the widely published RGB of pbrt's copper table, eta (0.200438,
  // 0.924033, 1.10221) and k (3.91295, 2.45285, 2.14219), was computed with a
  // plain 1/integral normalisation; pbrt-v3's FromSampled adds 470/471.
  Spectrum eta, k;
  std::string err;
  REQUIRE(Convert(StrParam("eta", "metal-Cu-eta"), &eta, &err));
  REQUIRE(Convert(StrParam("k", "metal-Cu-k"), &k, &err));
  const double e[3] = {0.200438, 0.924033, 1.10221}, kk[3] = {3.91295, 2.45285, 2.14219};
  for (int c = 0; c < 3; ++c) {
    CHECK(eta[c] == doctest::Approx(e[c] * kRiemann).epsilon(3e-3));
    CHECK(k[c] == doctest::Approx(kk[c] * kRiemann).epsilon(3e-3));
  }

  // Glasses: Schott catalogue n_d (587.56 nm) and Abbe number v_d.
  struct Glass { const char *name; double nd, vd; };
  for (Glass g : {Glass{"glass-BK7", 1.5168, 64.17}, Glass{"glass-BAF10", 1.67003, 47.11},
                  Glass{"glass-FK51A", 1.48656, 84.47}, Glass{"glass-LASF9", 1.85025, 32.17},
                  Glass{"glass-F5", 1.60342, 38.00}}) {
    CAPTURE(g.name);
    REQUIRE(GetNamedSpectrum(g.name, &l, &v));
    int n = int(l.size());
    double nd = InterpolateSpectrumSamples(l.data(), v.data(), n, 587.56f);
    double nF = InterpolateSpectrumSamples(l.data(), v.data(), n, 486.13f);
    double nC = InterpolateSpectrumSamples(l.data(), v.data(), n, 656.27f);
    CHECK(nd == doctest::Approx(g.nd).epsilon(2e-4));
    CHECK((nd - 1) / (nF - nC) == doctest::Approx(g.vd).epsilon(5e-3));
  }

  Spectrum s;
  CHECK_FALSE(Convert(StrParam("eta", "metal-Au-eta"), &s, &err));
  CHECK(err.find("named spectrum metal-Au-eta not available") != std::string::npos);
}

TEST_CASE("spectrum: .spd files, with file:line errors for malformed ones") {
  TempDir dir;
  dir.Write("ok.spd", "# comment line\n600 0.5  # trailing\n400 0.25\n\n500   0.75\n");
  std::vector<float> l, v;
  std::string err;
  REQUIRE(ReadSpectrumFile((dir.path / "ok.spd").string(), &l, &v, &err));
  REQUIRE(l.size() == 3);
  CHECK(l[0] == 400.f);  // sorted
  CHECK(v[0] == 0.25f);
  CHECK(v[2] == 0.5f);

  // Relative names resolve against the scene directory; the file form gives
  // the same result as the inline form.
  Spectrum fromFile, inlined;
  REQUIRE(Convert(StrParam("Kd", "ok.spd"), &fromFile, &err, dir.path.string()));
  REQUIRE(Convert(NumParam(ParamType::Spectrum, "spectrum", "Kd", {400, 0.25, 500, 0.75, 600, 0.5}), &inlined, &err));
  CHECK(fromFile == inlined);

  std::string bad = dir.Write("bad.spd", "400 0.5\n500 abc\n");
  CHECK_FALSE(ReadSpectrumFile(bad, &l, &v, &err));
  CHECK(err.find(bad + ":2:5:") != std::string::npos);
  CHECK(err.find("'abc'") != std::string::npos);

  std::string odd = dir.Write("odd.spd", "400 0.5\n500 0.6\n600\n");
  CHECK_FALSE(ReadSpectrumFile(odd, &l, &v, &err));
  CHECK(err.find(odd + ":3:") != std::string::npos);
  CHECK(err.find("odd number of values (5)") != std::string::npos);

  std::string empty = dir.Write("empty.spd", "# nothing\n");
  CHECK_FALSE(ReadSpectrumFile(empty, &l, &v, &err));
  CHECK(err.find("no values") != std::string::npos);

  std::string binary = dir.Write("bin.spd", std::string("400 0.5\n\x01\x02\xff", 11));
  CHECK_FALSE(ReadSpectrumFile(binary, &l, &v, &err));
  CHECK(err.find(":2:1:") != std::string::npos);

  Spectrum s;
  CHECK_FALSE(Convert(StrParam("Kd", "missing.spd"), &s, &err, dir.path.string()));
  CHECK(err.find("cannot open") != std::string::npos);
  CHECK(err.find("missing.spd") != std::string::npos);
  CHECK(err.find("\"spectrum Kd\"") != std::string::npos);
}

TEST_CASE("spectrum: pbrt-v3's Ag .spd files from the reference scenes") {
  fs::path dir = fs::path(LSC_SHARED_DIR) / "refs" / "scenes" / "spds";
  if (!fs::exists(dir / "Ag.eta.spd")) {
    MESSAGE("skipped: " << (dir / "Ag.eta.spd").string() << " not found");
    return;
  }
  Spectrum eta, k;
  std::string err;
  REQUIRE_MESSAGE(Convert(StrParam("eta", "Ag.eta.spd"), &eta, &err, dir.string()), err);
  REQUIRE_MESSAGE(Convert(StrParam("k", "Ag.k.spd"), &k, &err, dir.string()), err);
  // Silver: eta well below 1 and k of a few units across the visible range.
  for (int c = 0; c < 3; ++c) {
    CHECK(eta[c] > 0.f);
    CHECK(eta[c] < 0.5f);
    CHECK(k[c] > 1.5f);
    CHECK(k[c] < 6.f);
  }
  CHECK(k.r > k.b);  // k grows with wavelength
}
