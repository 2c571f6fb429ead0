#include "integrator/integrator.h"

#include "math/warp.h"

namespace lsc {

Spectrum SurfaceLe(const SurfaceInteraction &si, const Vec3f &w) {
  return si.areaLight ? si.areaLight->L(si, w) : Spectrum(0.f);
}

void ComputeScatteringFunctions(SurfaceInteraction *si, const RayDifferential &ray, MemoryArena &arena,
                                bool allowMultipleLobes, TransportMode mode) {
  si->ComputeDifferentials(ray);
  si->bsdf = nullptr;
  if (si->material) si->material->ComputeScatteringFunctions(si, arena, mode, allowMultipleLobes);
}

LightDistribution::LightDistribution(const Scene &scene, const std::string &strategy, SceneBuildContext &ctx,
                                     const SourceSpan &where) {
  std::vector<float> w(scene.lights.size(), 1.f);
  std::string s = strategy;
  if (s == "spatial") {
    ctx.Note(where, "lightsamplestrategy \"spatial\" is served by \"power\" in lsc (same estimate, different noise)");
    s = "power";
  } else if (s != "uniform" && s != "power") {
    ctx.Error(where, "light sample distribution type \"" + s + "\" unknown. Using \"spatial\".");
    s = "power";
  }
  if (s == "power")
    for (size_t i = 0; i < scene.lights.size(); ++i) w[i] = scene.lights[i]->Power().Luminance();
  if (!w.empty()) distrib_ = Distribution1D(w.data(), int(w.size()));
}

Spectrum EstimateDirect(const SurfaceInteraction &it, Vec2f uScattering, const Light &light, Vec2f uLight,
                        const Scene &scene, bool specular) {
  uint8_t bsdfFlags = specular ? uint8_t(BSDF_ALL) : uint8_t(BSDF_ALL & ~BSDF_SPECULAR);
  Spectrum Ld(0.f);
  Vec3f wi;
  float lightPdf = 0, scatteringPdf = 0;
  VisibilityTester vis;
  Spectrum Li = light.Sample_Li(it, uLight, &wi, &lightPdf, &vis);
  if (lightPdf > 0 && !Li.IsBlack()) {
    Spectrum f = it.bsdf->f(it.wo, wi, bsdfFlags) * AbsDot(wi, it.shading.n);
    scatteringPdf = it.bsdf->Pdf(it.wo, wi, bsdfFlags);
    if (!f.IsBlack() && vis.Unoccluded(scene)) {
      if (IsDeltaLight(light.flags)) Ld += f * Li / lightPdf;
      else Ld += f * Li * (PowerHeuristic(1, lightPdf, 1, scatteringPdf) / lightPdf);
    }
  }
  if (!IsDeltaLight(light.flags)) {
    uint8_t sampledType = 0;
    Spectrum f = it.bsdf->Sample_f(it.wo, &wi, uScattering, &scatteringPdf, bsdfFlags, &sampledType);
    f *= AbsDot(wi, it.shading.n);
    bool sampledSpecular = (sampledType & BSDF_SPECULAR) != 0;
    if (!f.IsBlack() && scatteringPdf > 0) {
      bool infinite = (light.flags & LIGHT_INFINITE) != 0;
      float weight = 1;
      if (!sampledSpecular && infinite) {
        lightPdf = light.Pdf_Li(it, wi, nullptr);
        if (lightPdf == 0) return Ld;
        weight = PowerHeuristic(1, scatteringPdf, 1, lightPdf);
      }
      Ray ray = it.SpawnRay(wi);
      SurfaceInteraction lightIsect;
      bool found = scene.Intersect(ray, &lightIsect);
      Spectrum Le(0.f);
      if (found) {
        if (lightIsect.areaLight == &light) {
          if (!sampledSpecular) {
            lightPdf = light.Pdf_Li(it, wi, &lightIsect);
            if (lightPdf == 0) return Ld;
            weight = PowerHeuristic(1, scatteringPdf, 1, lightPdf);
          }
          Le = lightIsect.areaLight->L(lightIsect, -wi);
        }
      } else if (infinite) {
        Le = light.Le(RayDifferential(ray));
      }
      if (!Le.IsBlack()) Ld += f * Le * (weight / scatteringPdf);
    }
  }
  return Ld;
}

void UniformSampleOneLight(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler,
                           const Distribution1D *distrib, const Spectrum &beta, GroupRadiance *L) {
  int nLights = int(scene.lights.size());
  if (nLights == 0) return;
  int lightNum;
  float lightPdf;
  if (distrib && distrib->Count() == nLights) {
    lightNum = distrib->SampleDiscrete(sampler.Get1D(), &lightPdf);
    if (lightPdf == 0) return;
  } else {
    lightNum = std::min(int(sampler.Get1D() * float(nLights)), nLights - 1);
    lightPdf = 1.f / float(nLights);
  }
  const Light &light = *scene.lights[size_t(lightNum)];
  Vec2f uLight = sampler.Get2D();
  Vec2f uScattering = sampler.Get2D();
  Spectrum Ld = EstimateDirect(it, uScattering, light, uLight, scene);
  L->Add(light.group, beta * Ld / lightPdf);
}

void UniformSampleAllLights(const SurfaceInteraction &it, const Scene &scene, Sampler &sampler,
                            const std::vector<int> &nLightSamples, const Spectrum &beta, GroupRadiance *L) {
  for (size_t j = 0; j < scene.lights.size(); ++j) {
    const Light &light = *scene.lights[j];
    int nSamples = nLightSamples[j];
    const Vec2f *uLightArray = sampler.Get2DArray(nSamples);
    const Vec2f *uScatteringArray = sampler.Get2DArray(nSamples);
    if (!uLightArray || !uScatteringArray) {
      Vec2f uLight = sampler.Get2D();
      Vec2f uScattering = sampler.Get2D();
      L->Add(light.group, beta * EstimateDirect(it, uScattering, light, uLight, scene));
    } else {
      Spectrum Ld(0.f);
      for (int k = 0; k < nSamples; ++k) Ld += EstimateDirect(it, uScatteringArray[k], light, uLightArray[k], scene);
      L->Add(light.group, beta * Ld / float(nSamples));
    }
  }
}

}  // namespace lsc
