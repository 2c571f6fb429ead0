// pbrt-v3's PathIntegrator, with pbrt-v4's pairing of next-event estimation
// and the continuation ray: at every non-specular vertex one light is
// sampled (SampleOneLightMis, one shadow ray) and the BSDF sample that
// continues the path is the other half of the MIS estimate, its emission
// weighted when it finds an emitter (PathState::misEmission). pbrt-v3 traced
// a third ray per vertex for that half (EstimateDirect); the estimate is the
// same in expectation, with per-path rather than per-light MIS weights.
// Emission counts whole at the camera vertex and after specular bounces;
// Russian roulette after 3 bounces with pbrt-v3's rrthreshold and eta
// scaling (the vertex steps are integrator.h's SurfaceVertex, shared with
// volpath); subsurface materials continue from a BSSRDF-sampled exit point
// (integrator/subsurface_step.h). A vertex with a BSSRDF keeps pbrt-v3's
// EstimateDirect: its transmitted samples leave through the exit point, so
// the continuation is not the BSDF half for those directions.
#include "integrator/integrator.h"
#include "integrator/subsurface_step.h"

namespace lsc {
namespace {

class PathIntegrator : public Integrator {
 public:
  PathIntegrator(const PathTracerParams &p, const Scene &scene, SceneBuildContext &ctx, const SourceSpan &where)
      : maxDepth(p.maxDepth), rrThreshold(p.rrThreshold), lightDistribution(scene, p.lightSampleStrategy, ctx, where) {}

  void Li(const RayDifferential &r, const Scene &scene, Sampler &sampler, MemoryArena &arena, GroupRadiance *L,
          int) const override {
    PathState path;
    path.ray = r;
    path.misLights = &lightDistribution;
    for (int bounces = 0;; ++bounces) {
      SurfaceInteraction isect;
      bool found = scene.Intersect(path.ray, &isect);
      // The hit's light distribution is fetched into the cache before the
      // BSDF is built: the spatial voxel grid is a cache miss per vertex,
      // which the BSDF work now hides.
      if (found && bounces < maxDepth) lightDistribution.Prefetch(isect.p);
      SurfaceStep step = SurfaceVertex(scene, sampler, arena, found, isect, bounces, maxDepth, &path, L,
                                       [&](const SurfaceInteraction &it) {
                                         // `it` is isect, whose point the BSDF setup leaves as it was
                                         if (it.bssrdf)
                                           SampleOneLight(it, scene, sampler, lightDistribution, path.beta, L);
                                         else SampleOneLightMis(it, scene, sampler, lightDistribution, path.beta, L);
                                       });
      if (step == SurfaceStep::Terminated) break;
      if (step == SurfaceStep::Crossed) {
        // Shadow rays stop at interfaces here (no media), so emission behind
        // one is not next-event estimation's (pbrt-v3's BSDF-sampled ray
        // stopped there too): BeginSurfaceVertex dropped misEmission.
        bounces--;
        continue;
      }
      if (isect.bssrdf && (path.sampledFlags & BSDF_TRANSMISSION)) {  // into a subsurface medium: continue from its exit point
        const SurfaceInteraction *pi = SampleSubsurfaceExit(isect, scene, sampler, arena, &path.beta);
        if (!pi) break;
        SampleOneLightMis(*pi, scene, sampler, lightDistribution, path.beta, L);
        if (!SampleSubsurfaceDirection(*pi, sampler, &path.beta, &path.ray, &path.specularBounce, &path.sampledPdf))
          break;
        path.PairWithLightSample(*pi);
      }
      if (!SurvivesRussianRoulette(&path, bounces, rrThreshold, sampler)) break;
    }
  }

  int maxDepth;
  float rrThreshold;
  LightDistribution lightDistribution;
};

std::unique_ptr<Integrator> CreatePath(const TextureParams &tp, const Scene &scene) {
  return std::make_unique<PathIntegrator>(GetPathTracerParams(tp), scene, tp.ctx, tp.where);
}

LSC_REGISTER_PLUGIN(IntegratorRegistry, "path", CreatePath);

}  // namespace
}  // namespace lsc
