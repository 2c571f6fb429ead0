// The subsurface scattering model (material/bssrdf.h) and its use by the
// path tracer:
//  - the tabulated photon-beam-diffusion profile integrates to the table's
//    rho_eff (checked against an independent fine quadrature of the
//    unsplined profile), the world-space profile Sr to rho_eff, and Pdf_Sr
//    to 1; Sample_Sr follows Pdf_Sr;
//  - SubsurfaceFromDiffuse inverts rho -> rho_eff (kdsubsurface's medium
//    reflects Kd in total);
//  - probe-ray sampling (Sample_S) is unbiased on a thick slab (one
//    intersection) and a thin one (two intersections along the probe, the
//    far face seeing the profile beyond the thickness);
//  - a path-traced kdsubsurface slab under a uniform sky has the radiance
//    the model predicts, (1 - Fr) Kd L, within its standard error.
#include <doctest/doctest.h>

#include <random>

#include "material/bssrdf.h"
#include "material/catmull_rom.h"
#include "material/disney_bxdf.h"
#include "material_test_util.h"
#include "math/warp.h"
#include "render_test_util.h"
#include "scene/scene.h"
#include "scene/scene_builder.h"

using namespace lsc;
using namespace lsc::test;

namespace {

// int_a^b f(s) 2 pi s ds with the substitution s = e^x (the profile spans
// many decades of radius), midpoint rule.
template <typename F>
double RadialIntegral(const F &f, double a, double b, int n = 20000) {
  double la = std::log(a), lb = std::log(b), h = (lb - la) / n, sum = 0;
  for (int i = 0; i < n; ++i) {
    double s = std::exp(la + (i + .5) * h);
    sum += f(float(s)) * 2 * Pi * s * s * h;
  }
  return sum;
}

// rho_eff of the table at albedo rho (the spline through rhoEff).
float RhoEffAt(const BSSRDFTable &t, float rho) {
  int offset;
  float w[4];
  REQUIRE(CatmullRomWeights(t.nRhoSamples, t.rhoSamples.data(), rho, &offset, w));
  float v = 0;
  for (int i = 0; i < 4; ++i)
    if (w[i] != 0) v += w[i] * t.rhoEff[size_t(offset + i)];
  return v;
}

}  // namespace

TEST_CASE("bssrdf: the profile table integrates to rho_eff") {
  const float g = 0, eta = 1.33f;
  auto table = SharedBeamDiffusionTable(g, eta);
  const BSSRDFTable &t = *table;
  REQUIRE(t.nRhoSamples == 100);
  REQUIRE(t.nRadiusSamples == 64);
  // rho_eff is the total diffuse reflectance: increasing in the albedo, 0
  // without scattering, about 1 without absorption (the diffusion
  // approximation overshoots by ~2% at rho = 1, as pbrt-v3's table does).
  CHECK(t.rhoEff[0] == doctest::Approx(0.f));
  for (int i = 1; i < t.nRhoSamples; ++i) CHECK(t.rhoEff[size_t(i)] > t.rhoEff[size_t(i - 1)]);
  CHECK(t.rhoEff.back() == doctest::Approx(1.f).epsilon(0.05));
  // The Catmull-Rom integral of the tabulated nodes against a fine
  // quadrature of the profile function itself (unit extinction).
  for (int i : {20, 50, 80, 95, 99}) {
    float rho = t.rhoSamples[size_t(i)];
    CAPTURE(rho);
    double fine = RadialIntegral(
        [&](float r) { return BeamDiffusionSS(rho, 1 - rho, g, eta, r) + BeamDiffusionMS(rho, 1 - rho, g, eta, r); },
        1e-6, t.radiusSamples.back(), 4000);
    CHECK(t.rhoEff[size_t(i)] == doctest::Approx(fine).epsilon(0.02));
    // The CDF ends at the integral.
    CHECK(t.profileCDF[size_t(i) * 64 + 63] == doctest::Approx(t.rhoEff[size_t(i)]));
  }
  // World units: with sigma_t = 7 the per-area profile Sr still integrates
  // to rho_eff, and Pdf_Sr to 1.
  SurfaceInteraction po = FlatInteraction();
  Spectrum sigma_s(6.9f, 5.f, 2.f), sigma_a = Spectrum(7.f) - sigma_s;
  TabulatedBSSRDF bssrdf(po, nullptr, TransportMode::Radiance, eta, sigma_a, sigma_s, t);
  for (int ch = 0; ch < 3; ++ch) {
    CAPTURE(ch);
    float rho = sigma_s[ch] / 7.f;
    double sr = RadialIntegral([&](float r) { return bssrdf.Sr(r)[ch]; }, 1e-7, 200.0 / 7);
    CHECK(sr == doctest::Approx(RhoEffAt(t, rho)).epsilon(0.01));
    double pdf = RadialIntegral([&](float r) { return bssrdf.Pdf_Sr(ch, r); }, 1e-7, 200.0 / 7);
    CHECK(pdf == doctest::Approx(1.0).epsilon(0.01));
  }
}

TEST_CASE("bssrdf: Sample_Sr follows Pdf_Sr (tabulated and Disney profiles)") {
  auto table = SharedBeamDiffusionTable(0.f, 1.33f);
  SurfaceInteraction po = FlatInteraction();
  TabulatedBSSRDF tabulated(po, nullptr, TransportMode::Radiance, 1.33f, Spectrum(0.2f), Spectrum(3.f, 1.f, .3f),
                            *table);
  DisneyBSSRDF disney(Spectrum(0.7f, 0.4f, 0.2f), Spectrum(0.05f, 0.2f, 1.f), po, 1.4f, nullptr,
                      TransportMode::Radiance);
  // Burley's profile integrates to R, its density to 1.
  for (int ch = 0; ch < 3; ++ch) {
    CHECK(RadialIntegral([&](float r) { return disney.Sr(r)[ch]; }, 1e-7, 100.0) ==
          doctest::Approx(disney.R[ch]).epsilon(0.01));
    CHECK(RadialIntegral([&](float r) { return disney.Pdf_Sr(ch, r); }, 1e-7, 100.0) ==
          doctest::Approx(1.0).epsilon(0.01));
  }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  for (int k = 0; k < 6; ++k) {
    const SeparableBSSRDF &bssrdf = k < 3 ? static_cast<const SeparableBSSRDF &>(tabulated) : disney;
    int ch = k % 3;
    const int n = 40000;
    std::vector<float> rs(n);
    for (auto &r : rs) r = bssrdf.Sample_Sr(ch, std::min(U(rng), OneMinusEpsilon));
    float median = bssrdf.Sample_Sr(ch, .5f);
    for (float R : {median * .2f, median, median * 3.f}) {
      double expected = RadialIntegral([&](float r) { return bssrdf.Pdf_Sr(ch, r); }, 1e-7, R);
      double frac = double(std::count_if(rs.begin(), rs.end(), [&](float r) { return r < R; })) / n;
      CAPTURE(ch);
      CAPTURE(R);
      CHECK(std::abs(frac - expected) < 4 * std::sqrt(expected * (1 - expected) / n) + 0.005);
    }
  }
}

TEST_CASE("bssrdf: the Disney profile's distance is 0.2 x scatterdistance (pbrt-v3)") {
  // Without the factor the light spread 5x further than in pbrt-v3 and the
  // parity scene's scatterdistance sphere came out 8 % dark.
  SurfaceInteraction po = FlatInteraction();
  const Spectrum sd(0.5f, 1.f, 2.f);
  DisneyBSSRDF disney(Spectrum(0.6f), sd, po, 1.5f, nullptr, TransportMode::Radiance);
  for (int ch = 0; ch < 3; ++ch) {
    const double d = 0.2 * sd[ch];
    for (double r : {0.1 * d, d, 4 * d}) {
      double expected = 0.6 * (std::exp(-r / d) + std::exp(-r / (3 * d))) / (8 * Pi * d * r);
      CHECK(disney.Sr(float(r))[ch] == doctest::Approx(expected).epsilon(1e-4));
    }
    // u = 1/2 falls in the second exponential (3 d): its radius 3 d log 1.5.
    const double median = disney.Sample_Sr(ch, .5f);
    CHECK(median == doctest::Approx(3 * d * std::log(1.5)).epsilon(1e-4));
  }
}

TEST_CASE("bssrdf: SubsurfaceFromDiffuse inverts the rho_eff table") {
  for (float eta : {1.33f, 1.5f}) {
    auto table = SharedBeamDiffusionTable(0.f, eta);
    Spectrum kd(0.8f, 0.4f, 0.05f), mfp(0.5f, 0.1f, 2.f), sa, ss;
    SubsurfaceFromDiffuse(*table, kd, mfp, &sa, &ss);
    for (int c = 0; c < 3; ++c) {
      CAPTURE(eta);
      CAPTURE(c);
      CHECK(sa[c] >= 0);
      CHECK(ss[c] >= 0);
      CHECK(sa[c] + ss[c] == doctest::Approx(1 / mfp[c]));  // extinction = 1 / mean free path
      float rho = ss[c] / (sa[c] + ss[c]);
      CHECK(RhoEffAt(*table, rho) == doctest::Approx(kd[c]).epsilon(1e-3));
    }
    // The medium then reflects Kd in total: end to end through Sr.
    TabulatedBSSRDF bssrdf(FlatInteraction(), nullptr, TransportMode::Radiance, eta, sa, ss, *table);
    for (int c = 0; c < 3; ++c)
      CHECK(RadialIntegral([&](float r) { return bssrdf.Sr(r)[c]; }, 1e-7, 500.0) ==
            doctest::Approx(kd[c]).epsilon(0.01));
    // Beyond the table's range the inversion clamps instead of extrapolating.
    SubsurfaceFromDiffuse(*table, Spectrum(1.5f, -1.f, 0.f), Spectrum(1.f), &sa, &ss);
    CHECK(ss[0] == doctest::Approx(1.f));
    CHECK(ss[1] == doctest::Approx(0.f));
  }
}

namespace {

// Sample_S from the point (0, 0, 0) of the top face z = 0 of a scene;
// returns the mean of Sp / pdf over exit points on the top face and on
// faces below it, per channel, with standard errors.
struct ProbeResult {
  double top[3] = {0, 0, 0}, bottom[3] = {0, 0, 0}, topErr[3] = {0, 0, 0}, bottomErr[3] = {0, 0, 0};
  const SeparableBSSRDF *bssrdf = nullptr;
};

ProbeResult Probe(const Scene &scene, MemoryArena &persistent, int n) {
  ProbeResult res;
  SurfaceInteraction po;
  REQUIRE(scene.Intersect(Ray(Vec3f(0.01f, 0.02f, 1), Vec3f(0, 0, -1)), &po));
  REQUIRE(po.material);
  po.wo = Vec3f(0, 0, 1);
  po.material->ComputeScatteringFunctions(&po, persistent, TransportMode::Radiance, true);
  REQUIRE(po.bssrdf);
  res.bssrdf = dynamic_cast<const SeparableBSSRDF *>(po.bssrdf);
  REQUIRE(res.bssrdf);
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  MemoryArena arena;
  double s2Top[3] = {0, 0, 0}, s2Bottom[3] = {0, 0, 0};
  for (int i = 0; i < n; ++i) {
    arena.Reset();
    SurfaceInteraction pi;
    float pdf = 0;
    float u1 = std::min(U(rng), OneMinusEpsilon);
    Vec2f u2(std::min(U(rng), OneMinusEpsilon), std::min(U(rng), OneMinusEpsilon));
    Spectrum S = po.bssrdf->Sample_S(scene, u1, u2, arena, &pi, &pdf);
    if (S.IsBlack() || pdf <= 0) continue;
    REQUIRE(pi.bsdf);
    CHECK(pi.wo.z == doctest::Approx(pi.shading.n.z));
    bool top = pi.p.z > -1e-3f;
    for (int c = 0; c < 3; ++c) {
      double v = S[c] / pdf;
      (top ? res.top : res.bottom)[c] += v;
      (top ? s2Top : s2Bottom)[c] += v * v;
    }
  }
  for (int c = 0; c < 3; ++c) {
    res.top[c] /= n;
    res.bottom[c] /= n;
    res.topErr[c] = std::sqrt(std::max(0.0, s2Top[c] / n - res.top[c] * res.top[c]) / n);
    res.bottomErr[c] = std::sqrt(std::max(0.0, s2Bottom[c] / n - res.bottom[c] * res.bottom[c]) / n);
  }
  return res;
}

const char *kKdSubsurface = "Material \"kdsubsurface\" \"rgb Kd\" [0.8 0.5 0.2] \"rgb mfp\" [0.1 0.1 0.1]\n";

std::unique_ptr<Scene> SlabScene(const std::string &shapes, const std::string &material = kKdSubsurface) {
  auto desc = ParseScene("Camera \"perspective\"\nWorldBegin\n" + material + shapes + "WorldEnd\n");
  BuildOptions opts;
  opts.quiet = true;
  auto scene = BuildScene(*desc, opts);
  REQUIRE(scene);
  return scene;
}

// Quads at height z, normal +z (up) or -z.
std::string Quad(float z, bool up) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "Shape \"trianglemesh\" \"integer indices\" [%s] \"point P\" [-50 -50 %g 50 -50 %g 50 50 %g -50 50 %g]\n",
                up ? "0 1 2 0 2 3" : "0 2 1 0 3 2", z, z, z, z);
  return buf;
}

}  // namespace

TEST_CASE("bssrdf: probe-ray sampling is unbiased on a thick and a thin slab") {
  MemoryArena persistent;
  const int n = 100000;
  {
    // One surface: every exit point is on it and the estimate is the
    // profile's integral, rho_eff = Kd (less the 0.1% beyond the probe
    // sphere's radius).
    auto scene = SlabScene(Quad(0, true));
    ProbeResult r = Probe(*scene, persistent, n);
    const float kd[3] = {0.8f, 0.5f, 0.2f};
    for (int c = 0; c < 3; ++c) {
      CAPTURE(c);
      CHECK(r.bottom[c] == 0);
      CHECK(std::abs(r.top[c] - kd[c]) < 4 * r.topErr[c] + 0.005 * kd[c]);
    }
  }
  {
    // The same for a Disney material with a scatter distance: its profile
    // integrates to the diffuse colour.
    auto scene = SlabScene(Quad(0, true), "Material \"disney\" \"rgb color\" [0.6 0.3 0.1] "
                                          "\"rgb scatterdistance\" [0.05 0.1 0.2]\n");
    ProbeResult r = Probe(*scene, persistent, n);
    const float R[3] = {0.6f, 0.3f, 0.1f};
    for (int c = 0; c < 3; ++c) {
      CAPTURE(c);
      CHECK(std::abs(r.top[c] - R[c]) < 4 * r.topErr[c] + 0.005 * R[c]);
    }
  }
  {
    // A slab thinner than the profile: normal probes cross both faces; the
    // far face, at vertical distance t, receives int_t^inf Sr(s) 2 pi s ds.
    const float t = 0.08f;
    auto scene = SlabScene(Quad(0, true) + Quad(-t, false));
    ProbeResult r = Probe(*scene, persistent, n);
    for (int c = 0; c < 3; ++c) {
      CAPTURE(c);
      double top = RadialIntegral([&](float s) { return r.bssrdf->Sr(s)[c]; }, 1e-7, 500.0);
      double bottom = RadialIntegral([&](float s) { return r.bssrdf->Sr(s)[c]; }, t, 500.0);
      CHECK(bottom > 0.05 * top);  // the thin slab really is translucent
      CHECK(std::abs(r.top[c] - top) < 4 * r.topErr[c] + 0.005 * top);
      CHECK(std::abs(r.bottom[c] - bottom) < 4 * r.bottomErr[c] + 0.005 * top);
    }
  }
}

TEST_CASE("bssrdf: a path-traced subsurface slab under a uniform sky has the predicted radiance") {
  // Semi-infinite medium (one large face, normal +z), no specular
  // reflection (Kr 0), uniform sky L = 1, seen along the normal. Light
  // enters with (1 - Fr(0)) / eta^2, the medium returns rho_eff = Kd of it,
  // and leaves through Sw with eta^2, which integrates (with the cosine) to
  // 1 against the sky: Lo = (1 - Fr(0)) Kd.
  const float eta = 1.33f;
  for (const char *integrator : {"path", "volpath"}) {
    CAPTURE(integrator);
    std::string scene =
        "LookAt 0 0 10  0 0 0  0 1 0\nCamera \"orthographic\"\n"
        "Film \"image\" \"integer xresolution\" [16] \"integer yresolution\" [16]\n"
        "Sampler \"random\" \"integer pixelsamples\" [64]\nIntegrator \"" + std::string(integrator) +
        "\" \"integer maxdepth\" [5]\n"
        "WorldBegin\nLightSource \"infinite\" \"rgb L\" [1 1 1]\n"
        "Material \"kdsubsurface\" \"rgb Kd\" [0.7 0.4 0.1] \"rgb mfp\" [0.05 0.05 0.05] \"rgb Kr\" [0 0 0]\n" +
        Quad(0, true) + "WorldEnd\n";
    RenderOptions opts;
    opts.seed = 3;
    LightGroupImage img = RenderText(scene, opts);
    std::vector<float> rgb = img.Combine();
    // Sw's normalisation, from the model's own definition.
    double sw = 0;
    const int nMu = 20000;
    for (int i = 0; i < nMu; ++i) {
      float mu = (float(i) + .5f) / nMu;
      sw += (1 - FrDielectric(mu, 1, eta)) / ((1 - 2 * FresnelMoment1(1 / eta)) * Pi) * mu * 2 * Pi / nMu;
    }
    CHECK(sw == doctest::Approx(1.0).epsilon(0.01));
    float F0 = FrDielectric(1, 1, eta);
    const float kd[3] = {0.7f, 0.4f, 0.1f};
    for (int c = 0; c < 3; ++c) {
      MeanStat m = PixelMean(rgb, c);
      double expected = (1 - F0) * kd[c] * sw;
      CAPTURE(c);
      CAPTURE(m.mean);
      CAPTURE(m.stderr_);
      CHECK(std::abs(m.mean - expected) < 4 * m.stderr_ + 0.005 * expected);
    }
  }
}

TEST_CASE("bssrdf: integrators without subsurface support get pbrt-v3's warning") {
  for (const char *integrator : {"bdpt", "mlt", "path", "volpath"}) {
    std::string text = std::string("Integrator \"") + integrator +
                       "\"\nCamera \"perspective\"\nWorldBegin\nMaterial \"kdsubsurface\"\nWorldEnd\n";
    auto desc = ParseString(text, "test.pbrt", ".");
    BuildOptions opts;
    opts.quiet = true;
    SceneBuildContext ctx(*desc, opts);
    REQUIRE(!desc->materials.empty());
    ctx.GetMaterial(int(desc->materials.size()) - 1);
    bool warned = false;
    for (auto &d : ctx.diagnostics)
      warned |= d.severity == Diagnostic::Severity::Warning &&
                d.message.find("does not support subsurface scattering") != std::string::npos;
    CAPTURE(integrator);
    bool supported = std::string(integrator) == "path" || std::string(integrator) == "volpath";
    CHECK(warned == !supported);
  }
}
