// BSDF checks for every material, built through the real material plugins:
//  - energy: the hemispherical-directional reflectance (estimated with the
//    BSDF's own sampling, specular lobes included) is <= 1 (+ 4 standard
//    errors) per channel;
//  - sampling consistency: the pdf Sample_f returns equals Pdf() for the
//    sampled direction, and the value equals f();
//  - unbiasedness: the Sample_f estimator of the integral of f |cos| agrees
//    with an independent uniform-sphere quadrature of f |cos|;
//  - reciprocity f(wo, wi) == f(wi, wo) for the reflection-only models.
#include <doctest/doctest.h>

#include <cstdio>
#include <filesystem>
#include <random>

#include "material/hair_bxdf.h"
#include "material_test_util.h"
#include "math/warp.h"

using namespace lsc;
using namespace lsc::test;

namespace {

struct Stats {
  double mean[3] = {0, 0, 0}, var[3] = {0, 0, 0};
  void From(const std::vector<Spectrum> &xs) {
    for (int c = 0; c < 3; ++c) {
      double s = 0, s2 = 0;
      for (auto &x : xs) {
        s += x[c];
        s2 += double(x[c]) * x[c];
      }
      double n = double(xs.size());
      mean[c] = s / n;
      var[c] = std::max(0.0, s2 / n - mean[c] * mean[c]) / n;  // variance of the mean
    }
  }
};

Vec3f Dir(float thetaDeg, float phiDeg) {
  float t = Radians(thetaDeg), p = Radians(phiDeg);
  return {std::sin(t) * std::cos(p), std::sin(t) * std::sin(p), std::cos(t)};
}

struct CheckOptions {
  bool hasDelta = false;      // specular lobes: skip the quadrature comparison
  bool reciprocal = false;
  float pdfTolerance = 1e-3f; // relative
  float energySlack = 0.01f;  // models that are not exactly energy-conserving get a documented slack
  // pbrt-v3's microfacet transmission f() is non-zero for some directions
  // its sampler can never produce (refraction through back-facing
  // microfacets, Walter et al.'s G has no visibility term): the sampling
  // estimator then sees less than the quadrature. Checked one-sided.
  bool transmissive = false;
  // Energy bound also from below the surface (see the disney case).
  bool energyFromBelow = true;
  float reciprocityTolerance = 2e-3f;  // relative
};

void CheckBSDF(const std::string &label, const std::string &materialText, const CheckOptions &opt,
               const std::string &searchDir = ".") {
  MiniScene scene(materialText, searchDir);
  INFO(label);
  REQUIRE(scene.Errors() == 0);
  auto material = scene.LastMaterial();
  REQUIRE(material);
  MemoryArena arena;
  std::mt19937_64 rng(12345);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  const float thetas[] = {8.f, 45.f, 78.f};
  for (float th : thetas) {
    for (int side = 0; side < 2; ++side) {
      Vec3f wo = Dir(th, 37.f);
      if (side == 1) wo.z = -wo.z;  // from below: transmissive models and two-sided behaviour
      CAPTURE(th);
      CAPTURE(side);
      arena.Reset();
      SurfaceInteraction si = ScatteringAtFlat(*material, wo, arena);
      REQUIRE(si.bsdf);
      const BSDF &bsdf = *si.bsdf;

      // Sample_f estimator (and pdf/f consistency).
      const int nSamples = 60000;
      std::vector<Spectrum> est;
      est.reserve(nSamples);
      int pdfMismatch = 0, fMismatch = 0, checked = 0;
      for (int i = 0; i < nSamples; ++i) {
        Vec3f wi;
        float pdf = 0;
        uint8_t type = 0;
        Spectrum f = bsdf.Sample_f(wo, &wi, Vec2f(std::min(U(rng), OneMinusEpsilon), std::min(U(rng), OneMinusEpsilon)),
                                   &pdf, BSDF_ALL, &type);
        if (pdf <= 0 || f.IsBlack()) {
          est.push_back(Spectrum(0.f));
          continue;
        }
        REQUIRE(std::isfinite(pdf));
        REQUIRE(!f.HasNaN());
        est.push_back(f * (AbsDot(wi, bsdf.ns) / pdf));
        if (!(type & BSDF_SPECULAR) && !opt.hasDelta) {
          ++checked;
          float p2 = bsdf.Pdf(wo, wi);
          if (std::abs(p2 - pdf) > opt.pdfTolerance * std::max(pdf, 1e-3f)) ++pdfMismatch;
          Spectrum f2 = bsdf.f(wo, wi);
          for (int c = 0; c < 3; ++c)
            if (std::abs(f2[c] - f[c]) > 1e-3f * std::max(f[c], 1e-3f)) {
              ++fMismatch;
              break;
            }
        }
      }
      // A handful of grazing samples may differ through rounding.
      CHECK(pdfMismatch <= std::max(2, checked / 2000));
      CHECK(fMismatch <= std::max(2, checked / 2000));
      Stats s;
      s.From(est);
      for (int c = 0; c < 3; ++c) {
        CAPTURE(c);
        CAPTURE(s.mean[c]);
        if (side == 0 || opt.energyFromBelow) CHECK(s.mean[c] <= 1 + opt.energySlack + 4 * std::sqrt(s.var[c]));
        CHECK(s.mean[c] >= 0);
      }

      if (!opt.hasDelta) {
        // Independent quadrature: uniform directions over the sphere.
        const int nQuad = 200000;
        std::vector<Spectrum> q;
        q.reserve(nQuad);
        for (int i = 0; i < nQuad; ++i) {
          Vec3f wi = UniformSphere(rng);
          q.push_back(bsdf.f(wo, wi) * (AbsDot(wi, bsdf.ns) * 4 * Pi));
        }
        Stats sq;
        sq.From(q);
        for (int c = 0; c < 3; ++c) {
          CAPTURE(c);
          CAPTURE(s.mean[c]);
          CAPTURE(sq.mean[c]);
          double tol = 4.5 * std::sqrt(s.var[c] + sq.var[c]) + 0.004;
          if (opt.transmissive) CHECK(s.mean[c] - sq.mean[c] <= tol);
          else CHECK(std::abs(s.mean[c] - sq.mean[c]) <= tol);
        }
      }

      if (opt.reciprocal) {
        for (int i = 0; i < 2000; ++i) {
          Vec3f wi = UniformSphere(rng);
          if (wi.z * wo.z <= 0) wi.z = -wi.z;
          Spectrum a = bsdf.f(wo, wi), b = bsdf.f(wi, wo);
          for (int c = 0; c < 3; ++c) REQUIRE(std::abs(a[c] - b[c]) <= opt.reciprocityTolerance * std::max(a[c], 1e-2f));
        }
      }
    }
  }
}

}  // namespace

TEST_CASE("material: matte and plastic (render's) pass the BSDF checks") {
  CheckBSDF("matte sigma 20", "Material \"matte\" \"rgb Kd\" [0.7 0.25 0.2] \"float sigma\" [20]",
            {.reciprocal = true});
  CheckBSDF("plastic", "Material \"plastic\" \"rgb Kd\" [0.1 0.25 0.6] \"rgb Ks\" [0.5 0.5 0.5] \"float roughness\" [0.05]",
            {.reciprocal = true});
  CheckBSDF("metal anisotropic", "Material \"metal\" \"float uroughness\" [0.05] \"float vroughness\" [0.3]",
            {.reciprocal = true});
}

TEST_CASE("material: uber") {
  CheckBSDF("uber opaque glossy", "Material \"uber\" \"rgb Kd\" [0.5 0.4 0.3] \"rgb Ks\" [0.3 0.3 0.3] \"float roughness\" [0.2]",
            {.reciprocal = true});
  CheckBSDF("uber anisotropic u only",
            "Material \"uber\" \"rgb Kd\" [0.2 0.5 0.2] \"float uroughness\" [0.05] \"float vroughness\" [0.4]",
            {.reciprocal = true});
  CheckBSDF("uber opacity + Kr + Kt",
            "Material \"uber\" \"rgb Kd\" [0.2 0.5 0.2] \"rgb Ks\" [0.3 0.3 0.3] \"rgb Kr\" [0.1 0.1 0.1] "
            "\"rgb Kt\" [0.2 0.2 0.2] \"float roughness\" [0.1] \"rgb opacity\" [0.6 0.6 0.6]",
            {.hasDelta = true});
}

TEST_CASE("material: substrate, translucent, mix") {
  CheckBSDF("substrate", "Material \"substrate\" \"rgb Kd\" [0.6 0.4 0.1] \"rgb Ks\" [0.2 0.2 0.2] "
            "\"float uroughness\" [0.05] \"float vroughness\" [0.2]", {.reciprocal = true});
  CheckBSDF("substrate defaults", "Material \"substrate\"", {.reciprocal = true});
  CheckBSDF("translucent", "Material \"translucent\" \"rgb Kd\" [0.5 0.5 0.3] \"rgb Ks\" [0.2 0.2 0.2] "
            "\"rgb reflect\" [0.5 0.5 0.5] \"rgb transmit\" [0.5 0.5 0.5] \"float roughness\" [0.1]",
            {.transmissive = true});
  CheckBSDF("mix matte/plastic",
            "MakeNamedMaterial \"a\" \"string type\" \"matte\" \"rgb Kd\" [0.8 0.1 0.1]\n"
            "MakeNamedMaterial \"b\" \"string type\" \"plastic\" \"rgb Kd\" [0.1 0.1 0.8]\n"
            "Material \"mix\" \"string namedmaterial1\" \"a\" \"string namedmaterial2\" \"b\" \"rgb amount\" [0.3 0.5 0.7]",
            {.reciprocal = true});
  CheckBSDF("mix matte/mirror",
            "MakeNamedMaterial \"a\" \"string type\" \"matte\" \"rgb Kd\" [0.8 0.1 0.1]\n"
            "MakeNamedMaterial \"b\" \"string type\" \"mirror\" \"rgb Kr\" [0.9 0.9 0.9]\n"
            "Material \"mix\" \"string namedmaterial1\" \"a\" \"string namedmaterial2\" \"b\" \"rgb amount\" [0.3 0.5 0.7]",
            {.hasDelta = true});
}

TEST_CASE("material: disney") {
  // Disney's diffuse + retro-reflection lobes are not energy-conserving
  // by design (Burley 2012: the retro-reflection boost at grazing angles);
  // the colours here keep the total below 1 except through that boost, hence
  // the slack of 0.05. Seen from below the surface, pbrt-v3's Disney
  // specular lobe evaluates its Fresnel term with a negative cosine, which
  // makes it a full mirror (F = 1): the albedo exceeds 1 there (pbrt-v3 does
  // the same; closed objects are only seen from outside).
  CheckBSDF("disney (refs materials.pbrt)",
            "Material \"disney\" \"rgb color\" [0.8 0.3 0.5] \"float metallic\" [0.2] \"float roughness\" [0.3] "
            "\"float clearcoat\" [0.5] \"float clearcoatgloss\" [0.8] \"float sheen\" [0.5] \"float speculartint\" [0.2]",
            {.reciprocal = true, .energySlack = 0.05f, .energyFromBelow = false});
  CheckBSDF("disney metallic anisotropic",
            "Material \"disney\" \"rgb color\" [0.9 0.6 0.3] \"float metallic\" [1] \"float roughness\" [0.4] "
            "\"float anisotropic\" [0.8]",
            {.reciprocal = true});
  CheckBSDF("disney thin transmissive",
            "Material \"disney\" \"rgb color\" [0.3 0.6 0.8] \"bool thin\" \"true\" \"float spectrans\" [0.4] "
            "\"float difftrans\" [0.5] \"float flatness\" [0.5] \"float roughness\" [0.4] \"float eta\" [1.4]",
            {.energySlack = 0.05f, .transmissive = true, .energyFromBelow = false});
  CheckBSDF("disney solid spectrans",
            "Material \"disney\" \"rgb color\" [0.7 0.7 0.7] \"float spectrans\" [0.8] \"float roughness\" [0.3]",
            {.energySlack = 0.05f, .transmissive = true, .energyFromBelow = false});
}

TEST_CASE("material: hair is a lossless-energy white furnace and samples exactly without absorption") {
  // pbrt-v3's own hair tests: with sigma_a = 0, the BSDF integrates to ~1
  // over the sphere, and f |cos| / pdf == 1 for every sampled direction.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  for (float beta : {0.2f, 0.5f, 0.9f}) {
    for (int trial = 0; trial < 4; ++trial) {
      float h = -1 + 2 * U(rng);
      HairBSDF hair(h, 1.55f, Spectrum(0.f), beta, beta, 0.f);
      Vec3f wo = UniformSphere(rng);
      double sum = 0;
      const int n = 100000;
      for (int i = 0; i < n; ++i) {
        Vec3f wi = UniformSphere(rng);
        sum += hair.f(wo, wi).Luminance() * std::abs(wi.z) * 4 * Pi;
      }
      CAPTURE(beta);
      CAPTURE(h);
      CHECK(sum / n == doctest::Approx(1).epsilon(0.06));
      for (int i = 0; i < 2000; ++i) {
        Vec3f wi;
        float pdf = 0;
        uint8_t t = 0;
        Spectrum f = hair.Sample_f(wo, &wi, Vec2f(U(rng), U(rng)), &pdf, &t);
        if (pdf > 0) CHECK(f.Luminance() * std::abs(wi.z) / pdf == doctest::Approx(1).epsilon(0.01));
        CHECK(hair.Pdf(wo, wi) == doctest::Approx(pdf).epsilon(0.01));
      }
    }
  }
}

TEST_CASE("material: hair with scale tilt samples consistently almost everywhere") {
  // With alpha != 0 pbrt-v3's sampling rotates theta per lobe; where the
  // rotated cosine changes sign (near the fibre axis) the sampled pdf and
  // Pdf() part ways. That is pbrt-v3's behaviour; it must stay rare.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> U(0.f, 1.f);
  int n = 0, bad = 0;
  for (int trial = 0; trial < 20; ++trial) {
    HairBSDF hair(-1 + 2 * U(rng), 1.55f, Spectrum(0.f), 0.3f, 0.3f, Radians(2.f));
    Vec3f wo = UniformSphere(rng);
    for (int i = 0; i < 1000; ++i) {
      Vec3f wi;
      float pdf = 0;
      uint8_t t = 0;
      Spectrum f = hair.Sample_f(wo, &wi, Vec2f(U(rng), U(rng)), &pdf, &t);
      if (!(pdf > 0)) continue;
      ++n;
      if (std::abs(hair.Pdf(wo, wi) - pdf) > 0.01f * pdf) ++bad;
      REQUIRE(!f.HasNaN());
    }
  }
  CHECK(n > 19000);
  CHECK(bad < n / 200);
}

TEST_CASE("material: hair material through the plugin (melanin) conserves energy") {
  MiniScene scene("Material \"hair\" \"float eumelanin\" [1.3] \"float beta_m\" [0.25] \"float alpha\" [2]");
  auto m = scene.LastMaterial();
  REQUIRE(m);
  MemoryArena arena;
  SurfaceInteraction si = ScatteringAtFlat(*m, Normalize(Vec3f(0.3f, 0.2f, 0.9f)), arena, Vec2f(0.5f, 0.3f));
  REQUIRE(si.bsdf);
  std::mt19937_64 rng(3);
  double sum[3] = {0, 0, 0};
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    Vec3f wi = UniformSphere(rng);
    Spectrum f = si.bsdf->f(si.wo, wi);
    for (int c = 0; c < 3; ++c) sum[c] += f[c] * AbsDot(wi, si.bsdf->ns) * 4 * Pi / n;
  }
  for (int c = 0; c < 3; ++c) {
    CHECK(sum[c] < 1.0);
    CHECK(sum[c] > 0.0);
  }
  // Brown (eumelanin) hair absorbs blue more than red.
  CHECK(sum[0] > sum[2]);
}

TEST_CASE("material: mix weights the first material by amount (pbrt-v3 MixMaterial)") {
  // amount 1 -> exactly the first material's BSDF; 0 -> the second's.
  for (float amount : {0.f, 1.f}) {
    MiniScene scene("MakeNamedMaterial \"a\" \"string type\" \"matte\" \"rgb Kd\" [0.8 0.1 0.1]\n"
                    "MakeNamedMaterial \"b\" \"string type\" \"matte\" \"rgb Kd\" [0.1 0.1 0.8]\n"
                    "Material \"mix\" \"string namedmaterial1\" \"a\" \"string namedmaterial2\" \"b\" \"rgb amount\" [" +
                    std::to_string(amount) + " " + std::to_string(amount) + " " + std::to_string(amount) + "]");
    auto m = scene.LastMaterial();
    REQUIRE(m);
    MemoryArena arena;
    SurfaceInteraction si = ScatteringAtFlat(*m, Vec3f(0, 0, 1), arena);
    Spectrum f = si.bsdf->f(si.wo, Normalize(Vec3f(0.2f, 0.1f, 1.f)));
    Spectrum expect = amount == 1 ? Spectrum(0.8f, 0.1f, 0.1f) : Spectrum(0.1f, 0.1f, 0.8f);
    for (int c = 0; c < 3; ++c) CHECK(f[c] == doctest::Approx(expect[c] * InvPi).epsilon(1e-5));
  }
}

TEST_CASE("material: mix with an undefined named material reports an error and still renders") {
  MiniScene scene("MakeNamedMaterial \"a\" \"string type\" \"matte\"\n"
                  "Material \"mix\" \"string namedmaterial1\" \"a\" \"string namedmaterial2\" \"nosuch\"");
  auto m = scene.LastMaterial();
  REQUIRE(m);
  CHECK(scene.Errors() >= 1);
}

TEST_CASE("material: fourier (tabulated gold from the pbrt-v3 scenes)") {
  std::string dir = std::string(LSC_SHARED_DIR) + "/refs/scenes";
  if (!std::filesystem::exists(dir + "/bsdfs/roughgold_alpha_0.2.bsdf")) {
    MESSAGE("skipped: " << dir << "/bsdfs/roughgold_alpha_0.2.bsdf not found");
    return;
  }
  // pbrt-v3 samples mu_i from a 1D spline of the a0 table while Pdf()
  // interpolates the table bicubically: the two densities agree to a few
  // percent, not exactly. Reciprocity is not checked: the spline
  // interpolation over (mu_i, mu_o) breaks it by ~1e-3 absolute in the
  // low-valued tails.
  CheckBSDF("fourier gold", "Material \"fourier\" \"string bsdffile\" \"bsdfs/roughgold_alpha_0.2.bsdf\"",
            {.pdfTolerance = 0.05f}, dir);
}

TEST_CASE("material: subsurface and kdsubsurface boundaries pass the BSDF checks and carry a BSSRDF") {
  // The BSDF is the dielectric boundary only (the medium is the BSSRDF's,
  // see material_bssrdf_test.cpp). Seen from inside, radiance transmitted
  // out gains the factor eta^2 (radiance compression, pbrt-v3's
  // non-symmetric BTDF), so the energy bound holds from outside only.
  CheckBSDF("kdsubsurface", "Material \"kdsubsurface\" \"rgb Kd\" [0.8 0.6 0.4] \"rgb mfp\" [0.1 0.1 0.1] \"float eta\" [1.33]",
            {.hasDelta = true, .energyFromBelow = false});
  CheckBSDF("subsurface Ketchup rough",
            "Material \"subsurface\" \"string name\" \"Ketchup\" \"float scale\" [5] \"float uroughness\" [0.05] "
            "\"float vroughness\" [0.05] \"bool remaproughness\" \"false\"",
            {.transmissive = true, .energyFromBelow = false});
  CheckBSDF("subsurface defaults (whole milk)", "Material \"subsurface\" \"float uroughness\" [0.1] \"float vroughness\" [0.1]",
            {.transmissive = true, .energyFromBelow = false});
  for (const char *text : {"Material \"subsurface\"", "Material \"kdsubsurface\""}) {
    MiniScene scene(text);
    auto m = scene.LastMaterial();
    REQUIRE(m);
    MemoryArena arena;
    SurfaceInteraction si = ScatteringAtFlat(*m, Vec3f(0, 0, 1), arena);
    CHECK(si.bsdf);
    CHECK(si.bssrdf);
  }
}
