// pbrt-v3's AOIntegrator ("ambientocclusion"): values up to pi (behaviour
// 14). Not light transport, so the film gets a single group "ao".
#include "integrator/integrator.h"

namespace lsc {
namespace {

class AOIntegrator : public Integrator {
 public:
  AOIntegrator(bool cosSample, int nSamples) : cosSample(cosSample), nSamples(nSamples) {}
  void Preprocess(const Scene &, Sampler &sampler) override {
    nSamples = sampler.RoundCount(nSamples);
    sampler.Request2DArray(nSamples);
  }
  std::vector<LightGroup> FilmGroups(const Scene &) const override { return {LightGroup{"ao", {}}}; }

  void Li(const RayDifferential &r, const Scene &scene, Sampler &sampler, MemoryArena &arena, GroupRadiance *L,
          int) const override {
    RayDifferential ray(r);
    SurfaceInteraction isect;
    for (;;) {
      if (!scene.Intersect(ray, &isect)) return;
      ComputeScatteringFunctions(&isect, ray, arena, true);
      if (isect.bsdf) break;
      ray = RayDifferential(isect.SpawnRay(ray.d));
    }
    Vec3f n = FaceForward(isect.n, -ray.d);
    Vec3f s = Normalize(isect.dpdu), t = Cross(isect.n, s);
    const Vec2f *u = sampler.Get2DArray(nSamples);
    float sum = 0;
    for (int i = 0; i < nSamples; ++i) {
      Vec2f ui = u ? u[i] : sampler.Get2D();
      Vec3f wi;
      float pdf;
      if (cosSample) {
        wi = CosineSampleHemisphere(ui);
        pdf = CosineHemispherePdf(std::abs(wi.z));
      } else {
        wi = UniformSampleHemisphere(ui);
        pdf = UniformHemispherePdf();
      }
      wi = Vec3f(s.x * wi.x + t.x * wi.y + n.x * wi.z, s.y * wi.x + t.y * wi.y + n.y * wi.z,
                 s.z * wi.x + t.z * wi.y + n.z * wi.z);
      if (!scene.IntersectP(isect.SpawnRay(wi))) sum += Dot(wi, n) / (pdf * float(nSamples));
    }
    L->Add(0, Spectrum(sum));
  }
  bool cosSample;
  int nSamples;
};

std::unique_ptr<Integrator> CreateAO(const TextureParams &tp, const Scene &) {
  bool cosSample = tp.GetBool("cossample", true);
  int n = tp.GetInt("nsamples", 64);
  tp.params.GetInts("pixelbounds");
  return std::make_unique<AOIntegrator>(cosSample, n);
}

LSC_REGISTER_PLUGIN(IntegratorRegistry, "ambientocclusion", CreateAO);
LSC_REGISTER_PLUGIN(IntegratorRegistry, "ao", CreateAO);

}  // namespace
}  // namespace lsc
