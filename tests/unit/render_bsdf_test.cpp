// BSDF checks: Fresnel limits, energy conservation (albedo = E[f cos / pdf]
// <= 1, with the Monte Carlo error measured), sampling consistency
// (Sample_f's pdf and value equal Pdf() and f() for the sampled direction),
// and normalisation of the sampling density (grid integral of Pdf over the
// sphere <= 1, close to 1 where no samples are lost).
#include <doctest/doctest.h>

#include <random>

#include "material/bxdf.h"
#include "math/warp.h"

using namespace lsc;

namespace {

SurfaceInteraction LocalFrame() {
  SurfaceInteraction si;
  si.Set(Vec3f(0, 0, 0), Vec3f(0, 0, 0), Vec2f(0, 0), Vec3f(0, 0, 1), Vec3f(1, 0, 0), Vec3f(0, 1, 0), Vec3f(),
         Vec3f(), 0, false);
  return si;
}

Vec3f Dir(float cosTheta, float phi) {
  float s = std::sqrt(std::max(0.f, 1 - cosTheta * cosTheta));
  return {s * std::cos(phi), s * std::sin(phi), cosTheta};
}

struct Albedo {
  double mean = 0, stderr_ = 0;
  double maxPdfRelErr = 0, maxFRelErr = 0;
};

Albedo MeasureAlbedo(const BSDF &bsdf, const Vec3f &wo, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> U(0.f, OneMinusEpsilon);
  double s = 0, s2 = 0;
  Albedo a;
  for (int i = 0; i < n; ++i) {
    Vec3f wi;
    float pdf = 0;
    uint8_t type = 0;
    Spectrum f = bsdf.Sample_f(wo, &wi, Vec2f(U(rng), U(rng)), &pdf, BSDF_ALL, &type);
    double w = 0;
    if (pdf > 0 && !f.IsBlack()) {
      w = f.g * AbsDot(wi, bsdf.ns) / pdf;
      if (!(type & BSDF_SPECULAR)) {
        float p2 = bsdf.Pdf(wo, wi);
        Spectrum f2 = bsdf.f(wo, wi);
        a.maxPdfRelErr = std::max(a.maxPdfRelErr, double(std::abs(p2 - pdf) / pdf));
        if (f.g > 1e-6f) a.maxFRelErr = std::max(a.maxFRelErr, double(std::abs(f2.g - f.g) / f.g));
      }
    }
    s += w;
    s2 += w * w;
  }
  a.mean = s / n;
  a.stderr_ = std::sqrt(std::max(0.0, s2 / n - a.mean * a.mean) / n);
  return a;
}

double PdfIntegral(const BSDF &bsdf, const Vec3f &wo, int nTheta, int nPhi) {
  double sum = 0;
  for (int i = 0; i < nTheta; ++i)
    for (int j = 0; j < nPhi; ++j) {
      float c = -1 + 2 * (float(i) + .5f) / float(nTheta), phi = 2 * Pi * (float(j) + .5f) / float(nPhi);
      sum += bsdf.Pdf(wo, Dir(c, phi));
    }
  return sum * (2.0 / nTheta) * (2 * M_PI / nPhi);
}

void CheckBSDF(const BSDF &bsdf, const std::string &name, bool lossless, double pdfIntegralMin,
               double pdfIntegralMax = 1.005) {
  for (float cosO : {0.9f, 0.5f, 0.15f}) {
    Vec3f wo = Normalize(Dir(cosO, 0.7f));
    Albedo a = MeasureAlbedo(bsdf, wo, 100000, 17);
    INFO(name << " cos(wo)=" << cosO << " albedo " << a.mean << " +- " << a.stderr_ << " pdf err "
              << a.maxPdfRelErr << " f err " << a.maxFRelErr);
    CHECK(a.mean <= 1 + 5 * a.stderr_ + 1e-4);
    if (lossless) CHECK(a.mean == doctest::Approx(1).epsilon(5 * a.stderr_ + 1e-4));
    CHECK(a.maxPdfRelErr < 1e-3);
    CHECK(a.maxFRelErr < 1e-3);
    if (pdfIntegralMin > 0) {
      double pi = PdfIntegral(bsdf, wo, 1000, 1000);
      INFO("pdf integral " << pi);
      CHECK(pi <= pdfIntegralMax);
      CHECK(pi >= pdfIntegralMin);
    }
  }
}

}  // namespace

TEST_CASE("bsdf: Fresnel limits") {
  CHECK(FrDielectric(1.f, 1.f, 1.5f) == doctest::Approx(0.04f).epsilon(1e-4));
  CHECK(FrDielectric(1e-6f, 1.f, 1.5f) == doctest::Approx(1.f).epsilon(1e-3));
  CHECK(FrDielectric(-0.3f, 1.f, 1.5f) == 1.f);  // total internal reflection from inside
  CHECK(FrDielectric(0.5f, 1.3f, 1.3f) == doctest::Approx(0.f));
  // A conductor without absorption is a dielectric.
  for (float c : {0.1f, 0.4f, 0.8f, 1.f})
    CHECK(FrConductor(c, Spectrum(1.f), Spectrum(1.5f), Spectrum(0.f)).g == doctest::Approx(FrDielectric(c, 1.f, 1.5f)).epsilon(1e-4));
  // Normal incidence: ((n-1)^2 + k^2) / ((n+1)^2 + k^2).
  float n = 0.2f, k = 3.9f;
  CHECK(FrConductor(1.f, Spectrum(1.f), Spectrum(n), Spectrum(k)).r ==
        doctest::Approx(((n - 1) * (n - 1) + k * k) / ((n + 1) * (n + 1) + k * k)).epsilon(1e-4));
  CHECK(RoughnessToAlpha(0.1f) > 0);
}

TEST_CASE("bsdf: energy conservation and sampling consistency") {
  SurfaceInteraction si = LocalFrame();
  {
    BSDF b(si);
    LambertianReflection l(Spectrum(1.f));
    b.Add(&l);
    CheckBSDF(b, "lambert", true, 0.999);
  }
  {
    BSDF b(si);
    OrenNayar on(Spectrum(1.f), 20.f);
    b.Add(&on);
    CheckBSDF(b, "orennayar", false, 0.999);
  }
  {
    BSDF b(si);
    MicrofacetReflection m(Spectrum(1.f), TrowbridgeReitz{0.5f, 0.5f}, Fresnel::NoOp());
    b.Add(&m);
    CheckBSDF(b, "TR a=0.5 reflection", false, 0.7);
  }
  {
    BSDF b(si);
    MicrofacetReflection m(Spectrum(1.f), TrowbridgeReitz{0.15f, 0.4f},
                           Fresnel::Conductor(Spectrum(1.f), Spectrum(0.2f, 0.9f, 1.1f), Spectrum(3.9f, 2.4f, 2.1f)));
    b.Add(&m);
    CheckBSDF(b, "anisotropic copper", false, 0);
  }
  {
    BSDF b(si);  // plastic
    LambertianReflection l(Spectrum(0.5f));
    MicrofacetReflection m(Spectrum(0.5f), TrowbridgeReitz{0.3f, 0.3f}, Fresnel::Dielectric(1.5f, 1.f));
    b.Add(&l);
    b.Add(&m);
    CheckBSDF(b, "plastic", false, 0.8);
  }
  {
    BSDF b(si, 1.5f);  // rough glass, importance transport (no eta^2 radiance scaling)
    TrowbridgeReitz d{0.4f, 0.4f};
    MicrofacetReflection r(Spectrum(1.f), d, Fresnel::Dielectric(1.f, 1.5f));
    MicrofacetTransmission t(Spectrum(1.f), d, 1.f, 1.5f, TransportMode::Importance);
    b.Add(&r);
    b.Add(&t);
    // pbrt-v3's MicrofacetTransmission::Pdf also counts back-facing
    // microfacets that Sample_f never produces, so its density integrates to
    // slightly more than 1 at grazing wo (reproduced on purpose).
    CheckBSDF(b, "rough glass", false, 0.7, 1.03);
  }
  {
    BSDF b(si);
    FresnelBlend fb(Spectrum(0.6f), Spectrum(0.3f), TrowbridgeReitz{0.3f, 0.3f});
    b.Add(&fb);
    CheckBSDF(b, "substrate", false, 0.8);
  }
}

TEST_CASE("bsdf: specular lobes carry exactly their reflectance") {
  SurfaceInteraction si = LocalFrame();
  Vec3f wo = Normalize(Vec3f(0.3f, 0.2f, 0.8f));
  {
    BSDF b(si);
    SpecularReflection m(Spectrum(0.9f), Fresnel::NoOp());
    b.Add(&m);
    Vec3f wi;
    float pdf;
    Spectrum f = b.Sample_f(wo, &wi, Vec2f(0.3f, 0.6f), &pdf);
    CHECK(pdf == 1.f);
    CHECK(f.g * AbsDot(wi, b.ns) / pdf == doctest::Approx(0.9f));
    CHECK(wi.z == doctest::Approx(wo.z));
    CHECK(b.f(wo, wi).IsBlack());
  }
  {
    // Smooth dielectric in importance mode: every sample has weight exactly 1
    // (R = T = 1), reflection chosen with probability F.
    BSDF b(si, 1.5f);
    FresnelSpecular fs(Spectrum(1.f), Spectrum(1.f), 1.f, 1.5f, TransportMode::Importance);
    b.Add(&fs);
    int reflections = 0;
    const int n = 20000;
    for (int i = 0; i < n; ++i) {
      Vec3f wi;
      float pdf;
      uint8_t type = 0;
      Spectrum f = b.Sample_f(wo, &wi, Vec2f((float(i) + .5f) / n, 0.5f), &pdf, BSDF_ALL, &type);
      REQUIRE(pdf > 0);
      CHECK(f.g * AbsDot(wi, b.ns) / pdf == doctest::Approx(1.f).epsilon(1e-4));
      if (type & BSDF_REFLECTION) ++reflections;
    }
    CHECK(double(reflections) / n == doctest::Approx(FrDielectric(wo.z, 1.f, 1.5f)).epsilon(1e-3));
  }
}
