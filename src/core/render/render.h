// The render driver: SceneDescription -> LightGroupImage.
//
// Tiles of 16x16 pixels are rendered in parallel (TBB); each tile uses a
// sampler clone seeded by (seed, tile index) and splats into its own film
// tile. Tiles are scheduled in phases by (tx mod c, ty mod c) with c chosen
// from the filter radius so that tiles rendered in the same phase never
// touch the same pixel: the image is then bit-identical for any number of
// threads.
#pragma once
#include <cstdint>
#include <vector>

#include "film/light_group_image.h"
#include "parser/scene_description.h"

namespace lsc {

struct RenderOptions {
  int nThreads = 0;          // 0 = all cores
  int sppOverride = -1;      // > 0 replaces the sampler's pixelsamples
  uint64_t seed = 0;
  bool quick = false;        // pbrt-v3 --quick: 1/4 resolution per axis, 1 spp, fewer light samples
  bool quiet = false;        // no progress bar, no diagnostics on stderr
  bool haveCrop = false;     // crop overrides Film "cropwindow"
  float crop[4] = {0, 1, 0, 1};
  bool halves = false;       // keep two half-sample estimates (even / odd sample index)
  // Per SceneDescription::lights index, empty = all 1: multiplies emitted
  // power (verification renders). A light with scale 0 is left out.
  std::vector<float> lightScale;
};

struct RenderStats {
  double seconds = 0, samplesPerSecond = 0;
  int64_t rays = 0, cameraSamples = 0;
  size_t peakRSSBytes = 0;
  double buildSeconds = 0;
  int warnings = 0, errors = 0;
};

LightGroupImage Render(const SceneDescription &desc, const RenderOptions &options, RenderStats *stats = nullptr);

// Peak resident set size of this process (VmHWM), 0 if unknown.
size_t PeakRSSBytes();

}  // namespace lsc
