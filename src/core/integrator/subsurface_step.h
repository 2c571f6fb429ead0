// The subsurface step of pbrt-v3's path tracers (PathIntegrator and
// VolPathIntegrator): when the BSDF sampled at `isect` a transmission into a
// material with a BSSRDF, the path continues from an exit point pi instead
// of the refracted ray:
//
//   const SurfaceInteraction *pi = SampleSubsurfaceExit(isect, scene, sampler, arena, &beta);
//   if (!pi) break;
//   <next-event estimation at *pi with weight beta, the integrator's own>
//   if (!SampleSubsurfaceDirection(*pi, sampler, &beta, &ray, &specularBounce)) break;
//
// Sample order (1D exit choice, 2D exit point, then the caller's direct
// lighting, then 2D exit direction) is pbrt-v3's.
#pragma once
#include "geometry/interaction.h"
#include "sampler/sampler.h"
#include "spectrum/spectrum.h"
#include "util/memory_arena.h"

namespace lsc {

class Scene;

// Samples the exit point (BSSRDF::Sample_S) and multiplies *beta by
// S / pdf. Returns pi (in the arena, with its BSDF: the BSSRDF's directional
// lobe) or nullptr when the path ends there (no exit point found).
const SurfaceInteraction *SampleSubsurfaceExit(const SurfaceInteraction &isect, const Scene &scene, Sampler &sampler,
                                               MemoryArena &arena, Spectrum *beta);

// Samples the direction leaving pi, multiplies *beta by f |cos| / pdf and
// sets *ray (spawned from pi), *specularBounce and (when given) *pdfOut, the
// sampled direction's density. False when the path ends.
bool SampleSubsurfaceDirection(const SurfaceInteraction &pi, Sampler &sampler, Spectrum *beta, RayDifferential *ray,
                               bool *specularBounce, float *pdfOut = nullptr);

}  // namespace lsc
