// pbrt-v3's VolPathIntegrator: the path tracer extended with participating
// media. At each step the ray's medium samples a scattering distance; a
// medium event does next-event estimation with the phase function and then
// samples the phase function, a surface event does what the path tracer
// does. Shadow rays carry the media's transmittance (VisibilityTester::Tr)
// and pass through interface surfaces (no material).
//
// As in the path tracer, next-event estimation samples the lights only and
// the continuation ray (phase or BSDF sampled, its transmittance the
// medium's own distance sampling) is the other half of its MIS estimate
// (pbrt-v4's VolPathIntegrator does the same): emission it finds after a
// scattering vertex is weighted against the light-sampling density there
// (PathState::misEmission). pbrt-v3 traced a third ray per vertex for that
// half (EstimateDirect with handleMedia, kept here as EstimateDirectMedia
// for vertices with a BSSRDF, whose transmitted samples leave through the
// exit point instead).
//
// Infinite lights are paired too, at every vertex but those with a BSSRDF
// (see Li); in directions whose last stretch lies in
// a medium with pbrt-v3's own MIS weights (EscapedInfiniteLights below):
// there the shadow ray's segment ends at twice the scene's radius while a
// continuation (and pbrt-v3's BSDF-sampled ray) in a homogeneous medium
// never escapes, so the two halves estimate different integrals and the
// image depends on the weights; with pbrt-v3's weights each half has the
// expectation of pbrt-v3's.
//
// Light groups: next-event contributions go to the sampled light's group;
// emission found by a phase/BSDF-sampled ray (camera vertex, after specular
// bounces, and the MIS half of direct lighting) goes to the group of the
// emitter that was hit. Media do not emit, so the groups still sum to the
// beauty image and each is linear in its light's power.
#include "integrator/integrator.h"
#include "integrator/subsurface_step.h"
#include "medium/medium.h"

namespace lsc {
namespace {

// A scattering vertex for direct lighting: a surface with a BSDF or a point
// in a medium with a phase function.
struct ScatterPoint {
  const Interaction *it;
  const SurfaceInteraction *si = nullptr;   // surface vertex
  const MediumInteraction *mi = nullptr;    // medium vertex

  // f * |cos| (surface) or phase value (medium) and the density of
  // sampling wi by the BSDF / phase function.
  Spectrum F(const Vec3f &wi, uint8_t flags, float *pdf) const {
    if (si) {
      *pdf = si->bsdf->Pdf(si->wo, wi, flags);
      return si->bsdf->f(si->wo, wi, flags) * AbsDot(wi, si->shading.n);
    }
    float p = mi->phase->p(mi->wo, wi);
    *pdf = p;
    return Spectrum(p);
  }
  Spectrum SampleF(Vec2f u, Vec3f *wi, float *pdf, uint8_t flags, bool *specular) const {
    if (si) {
      uint8_t sampled = 0;
      Spectrum f = si->bsdf->Sample_f(si->wo, wi, u, pdf, flags, &sampled);
      *specular = (sampled & BSDF_SPECULAR) != 0;
      return f * AbsDot(*wi, si->shading.n);
    }
    *specular = false;
    float p = mi->phase->Sample_p(mi->wo, wi, u);
    *pdf = p;
    return Spectrum(p);
  }
};

// pbrt-v3's EstimateDirect with handleMedia: light sampling with shadow-ray
// transmittance, and BSDF/phase sampling through interfaces and media, MIS
// combined. Returns the contribution of `light` (its group's).
Spectrum EstimateDirectMedia(const ScatterPoint &sp, Vec2f uScattering, const Light &light, Vec2f uLight,
                             const Scene &scene, Sampler &sampler) {
  const uint8_t flags = uint8_t(BSDF_ALL & ~BSDF_SPECULAR);
  const Interaction &it = *sp.it;
  Spectrum Ld(0.f);
  Vec3f wi;
  float lightPdf = 0, scatteringPdf = 0;
  VisibilityTester vis;
  Spectrum Li = light.Sample_Li(it, uLight, &wi, &lightPdf, &vis);
  BlameSampledLight(light.descIndex);
  if (lightPdf > 0 && !Li.IsBlack()) {
    Spectrum f = sp.F(wi, flags, &scatteringPdf);
    if (!f.IsBlack()) {
      Li *= vis.Tr(scene, sampler);
      if (!Li.IsBlack()) {
        if (IsDeltaLight(light.flags)) Ld += f * Li / lightPdf;
        else Ld += f * Li * (PowerHeuristic(1, lightPdf, 1, scatteringPdf) / lightPdf);
      }
    }
  }
  if (IsDeltaLight(light.flags)) return Ld;

  bool sampledSpecular = false;
  Spectrum f = sp.SampleF(uScattering, &wi, &scatteringPdf, flags, &sampledSpecular);
  if (f.IsBlack() || scatteringPdf == 0) return Ld;
  SurfaceInteraction lightIsect;
  Spectrum Tr;
  bool found = IntersectTr(scene, it.SpawnRay(wi), sampler, &lightIsect, &Tr);
  Spectrum Le(0.f);
  const Interaction *hit = nullptr;
  if (found) {
    if (lightIsect.areaLight == &light) {
      Le = lightIsect.areaLight->L(lightIsect, -wi);
      hit = &lightIsect;
    }
  } else if (light.flags & LIGHT_INFINITE) {
    Le = light.Le(RayDifferential(it.SpawnRay(wi)));
  }
  if (Le.IsBlack() || Tr.IsBlack()) return Ld;
  float weight = 1;
  if (!sampledSpecular) {
    lightPdf = light.Pdf_Li(it, wi, hit);
    if (lightPdf == 0) return Ld;
    weight = PowerHeuristic(1, scatteringPdf, 1, lightPdf);
  }
  return Ld + f * Le * Tr * (weight / scatteringPdf);
}

// One light chosen by `lights` at the scattering point (with the surface's
// shading normal; none in a medium, where the phase function has no side).
void SampleOneLightMedia(const ScatterPoint &sp, const Scene &scene, Sampler &sampler, const LightDistribution &lights,
                         const Spectrum &beta, GroupRadiance *L) {
  if (scene.lights.empty()) return;
  SampledLight s = sp.si ? lights.Sample(sp.it->p, sp.si->shading.n, sampler.Get1D(), LightHorizon(*sp.si))
                         : lights.Sample(sp.it->p, Vec3f(0, 0, 0), sampler.Get1D());
  if (!s.light || !(s.pmf > 0)) return;
  Vec2f uLight = sampler.Get2D();
  Vec2f uScattering = sampler.Get2D();
  Spectrum Ld = EstimateDirectMedia(sp, uScattering, *s.light, uLight, scene, sampler);
  L->Add(s.light->group, beta * Ld / s.pmf);
}

// Infinite lights. The shadow ray to one ends at twice the scene's radius;
// the continuation (and pbrt-v3's BSDF-sampled ray) goes to infinity. Where
// the last stretch of direction wi (past the last interface) is vacuum both
// see the same transmittance, so the path tracer's pairing applies: power
// heuristic of pmf x Pdf_Li against the continuation's density
// (EmissionMisWeight). Where it is a medium they differ: a homogeneous fog
// around the camera gives the shadow ray exp(-sigma_t (2R - ...)) but the
// continuation never escapes (its free flight always ends in a collision,
// as pbrt-v3's BSDF ray's transmittance to infinity is 0). The halves then
// estimate different integrals and the sum depends on the weights (the
// pairing's weights gave -0.46 % sky with the spatial strategy and -11 %
// with bvh). So there both halves keep pbrt-v3's EstimateDirect weight
// functions: PowerHeuristic(Pdf_Li, pdf) for the light sample,
// PowerHeuristic(pdf, Pdf_Li) for the BSDF/phase sample, pdf the phase
// function's or the BSDF's over its non-specular lobes (the flags it
// samples with), the light pmf outside both. The continuation's direction
// density differs from pbrt-v3's BSDF ray's (all lobes, no light choice),
// but its expectation, the integral of f Le Tr times the weight, is the
// same. Both halves decide by the same function of (vertex, wi): the
// shadow ray by the medium of its last piece, the continuation by its
// medium when it escapes. So the image is pbrt-v3's in expectation, with
// one ray fewer per vertex.
constexpr uint8_t kNonSpecular = uint8_t(BSDF_ALL & ~BSDF_SPECULAR);

// pbrt-v3's BSDF-half weight for escaped emission from infinite `light`
// found by the continuation of path.prev in direction wi: zero where its
// next-event estimation never picks the light (pmf 0) or where Pdf_Li is
// 0 (EstimateDirect then returns before adding it).
float InfiniteLightBsdfHalfWeight(const PathState &path, const Light &light, const Vec3f &wi) {
  const Vec3f horizon = path.prevBsdf ? LightHorizon(*path.prevBsdf, path.prev.wo) : Vec3f(0, 0, 0);
  if (!(path.misLights->Pmf(path.prev.p, path.prevShadingN, light, horizon) > 0)) return 0;
  const float lightPdf = light.Pdf_Li(path.prev, wi, nullptr);
  if (!(lightPdf > 0)) return 0;
  // In a medium the continuation sampled the phase function: its density
  // is the phase value, which sampledPdf holds.
  const float scatteringPdf = path.prevBsdf ? path.prevBsdf->Pdf(path.prev.wo, wi, kNonSpecular) : path.sampledPdf;
  return PowerHeuristic(1, scatteringPdf, 1, lightPdf);
}

// The continuation escaped (no surface, no collision): the BSDF half of the
// last vertex's estimate for every infinite light, weighted as above by
// the medium it escaped in.
void EscapedInfiniteLights(const PathState &path, const Scene &scene, GroupRadiance *L) {
  for (const Light *light : scene.infiniteLights) {
    Spectrum Le = light->Le(path.ray);
    if (Le.IsBlack()) continue;
    const float w = path.ray.medium ? InfiniteLightBsdfHalfWeight(path, *light, path.ray.d)
                                    : EmissionMisWeight(path, *light, path.ray.d, nullptr);
    if (w > 0) L->Add(light->group, path.beta * Le * w);
  }
}

// Next-event estimation paired with the continuation (the path tracer's
// SampleOneLightMis with transmittance): one light, one shadow ray through
// media and interfaces, weighted by the power heuristic of pmf x Pdf_Li
// against the density the continuation samples wi with (phase function, or
// the BSDF over BSDF_ALL); infinite lights seen through a medium's last
// stretch with pbrt-v3's weights (above). The sampler dimensions are
// SampleOneLightMedia's.
void SampleOneLightMediaMis(const ScatterPoint &sp, const Scene &scene, Sampler &sampler,
                            const LightDistribution &lights, const Spectrum &beta, GroupRadiance *L) {
  if (scene.lights.empty()) return;
  SampledLight s = sp.si ? lights.Sample(sp.it->p, sp.si->shading.n, sampler.Get1D(), LightHorizon(*sp.si))
                         : lights.Sample(sp.it->p, Vec3f(0, 0, 0), sampler.Get1D());
  if (!s.light || !(s.pmf > 0)) return;
  const Light &light = *s.light;
  Vec2f uLight = sampler.Get2D();
  sampler.Skip2D();  // EstimateDirectMedia's phase/BSDF sample: the continuation is that half here
  Vec3f wi;
  float lightPdf = 0;
  VisibilityTester vis;
  Spectrum Li = light.Sample_Li(*sp.it, uLight, &wi, &lightPdf, &vis);
  BlameSampledLight(light.descIndex);
  if (!(lightPdf > 0) || Li.IsBlack()) return;
  float scatteringPdf = 0;
  Spectrum f = sp.F(wi, BSDF_ALL, &scatteringPdf);
  if (f.IsBlack()) return;
  const Medium *last = nullptr;  // of the shadow ray's last piece
  Li *= Transmittance(scene, vis.p0, vis.p1, sampler, &last);
  if (Li.IsBlack()) return;
  const float pLight = s.pmf * lightPdf;
  float weight = 1;
  if ((light.flags & LIGHT_INFINITE) && last) {  // pbrt-v3's weight (no pmf, non-specular lobes)
    const float pdf = sp.si ? sp.si->bsdf->Pdf(sp.si->wo, wi, kNonSpecular) : scatteringPdf;
    weight = PowerHeuristic(1, lightPdf, 1, pdf);
  } else if (!IsDeltaLight(light.flags)) {
    weight = PowerHeuristic(1, pLight, 1, scatteringPdf);
  }
  L->Add(light.group, beta * f * Li * (weight / pLight));
}

class VolPathIntegrator : public Integrator {
 public:
  VolPathIntegrator(const PathTracerParams &p, const Scene &scene, SceneBuildContext &ctx, const SourceSpan &where)
      : maxDepth(p.maxDepth), rrThreshold(p.rrThreshold), lightDistribution(scene, p.lightSampleStrategy, ctx, where) {}

  void Li(const RayDifferential &r, const Scene &scene, Sampler &sampler, MemoryArena &arena, GroupRadiance *L,
          int) const override {
    PathState path;
    path.ray = r;
    path.misLights = &lightDistribution;
    path.misInfiniteLights = false;    // escapes: EscapedInfiniteLights (weights by the last medium)
    path.misCrossesInterfaces = true;  // shadow rays pass interfaces (VisibilityTester::Tr)
    // Infinite lights are paired with the continuation at every vertex
    // without a BSSRDF, as in the path tracer (each direction's weights are
    // the same in both halves, so the image's expectation does not depend
    // on where they are paired). Session 9 kept pbrt-v3's estimate, with its
    // own BSDF ray, at surfaces in vacuum or in a grid medium: pairing there
    // gave 1.6x the beauty's variance on int-volpath-grid's floor while the
    // light choice gave the sky its whole Li / pdf. With the spatial
    // strategy's NeeShare weighting (integrator.cpp) pairing everywhere is
    // the better choice: equal-spp relMSE against pbrt-v3's references
    // (random 64 spp, 4 seeds) int-volpath-grid 0.00275 paired everywhere vs
    // 0.00267 not, int-volpath-homog 0.0070 vs 0.0074, and on the refs path
    // scenes rendered with volpath shapes-curves 0.00173 vs 0.00576,
    // shapes-quadrics 0.0041 vs 0.0061, materials 0.0096 vs 0.0132.
    for (int bounces = 0;; ++bounces) {
      SurfaceInteraction isect;
      bool found = scene.Intersect(path.ray, &isect);
      MediumInteraction mi;
      if (path.ray.medium) {
        Ray seg = path.ray;
        if (found) seg.tMax = Length(isect.p - path.ray.o) / Length(path.ray.d);
        path.beta *= path.ray.medium->Sample(seg, sampler, &mi);
      }
      if (path.beta.IsBlack()) break;

      if (mi.IsValid()) {
        if (bounces >= maxDepth) break;
        ScatterPoint sp{&mi, nullptr, &mi};
        SampleOneLightMediaMis(sp, scene, sampler, lightDistribution, path.beta, L);
        Vec3f wi;
        path.sampledPdf = mi.phase->Sample_p(mi.wo, &wi, sampler.Get2D());
        path.ray = RayDifferential(mi.SpawnRay(wi));
        path.specularBounce = false;
        path.PairWithLightSample(mi, Vec3f(0, 0, 0), nullptr);
      } else {
        // A surface: the path tracer's vertex, with transmittance on the
        // shadow rays; interfaces let the ray on into the medium behind them.
        if (!found && path.misEmission && !(bounces == 0 || path.specularBounce)) EscapedInfiniteLights(path, scene, L);
        SurfaceStep step = SurfaceVertex(
            scene, sampler, arena, found, isect, bounces, maxDepth, &path, L, [&](const SurfaceInteraction &it) {
              ScatterPoint sp{&it, &it, nullptr};
              if (it.bssrdf) SampleOneLightMedia(sp, scene, sampler, lightDistribution, path.beta, L);
              else SampleOneLightMediaMis(sp, scene, sampler, lightDistribution, path.beta, L);
            });
        if (step == SurfaceStep::Terminated) break;
        if (step == SurfaceStep::Crossed) {
          // Shadow rays pass interfaces (VisibilityTester::Tr), so the
          // continuation stays the BSDF half of the last vertex's estimate.
          bounces--;
          continue;
        }
        if (isect.bssrdf && (path.sampledFlags & BSDF_TRANSMISSION)) {  // into a subsurface medium: continue from its exit point
          const SurfaceInteraction *pi = SampleSubsurfaceExit(isect, scene, sampler, arena, &path.beta);
          if (!pi) break;
          SampleOneLightMediaMis(ScatterPoint{pi, pi, nullptr}, scene, sampler, lightDistribution, path.beta, L);
          if (!SampleSubsurfaceDirection(*pi, sampler, &path.beta, &path.ray, &path.specularBounce, &path.sampledPdf))
            break;
          path.PairWithLightSample(*pi);
        }
      }
      if (!SurvivesRussianRoulette(&path, bounces, rrThreshold, sampler)) break;
    }
  }

  int maxDepth;
  float rrThreshold;
  LightDistribution lightDistribution;
};

std::unique_ptr<Integrator> CreateVolPath(const TextureParams &tp, const Scene &scene) {
  return std::make_unique<VolPathIntegrator>(GetPathTracerParams(tp), scene, tp.ctx, tp.where);
}

LSC_REGISTER_PLUGIN(IntegratorRegistry, "volpath", CreateVolPath);

}  // namespace
}  // namespace lsc
