// pbrt-v3's BDPTIntegrator ("bdpt"): one camera subpath and one light
// subpath per pixel sample, every (s, t) connection with MIS, light tracing
// (t = 1) splatted. Parameters: maxdepth (5), visualizestrategies,
// visualizeweights, pixelbounds, lightsamplestrategy ("power").
//
// Light groups: see bdpt.h. Camera-side strategies (t >= 2) go through the
// film tile as a GroupRadiance; t = 1 splats are recorded per group and
// half (splat_list.h) and folded in at the end.
//
// A part (--sample-range A:B) takes sample indices [A, B) of every pixel;
// its light-tracing splats stay apart from the sums (LightGroupImage
// splats, scaled for the whole render's samples), since folding them in
// needs the filter weights of all parts (LightGroupImage::FoldSplats, done
// by the merge).
//
// Work units are 16-pixel strips of the 16x16 tiles; a strip uses the
// sampler clone of its tile (as the render driver does). Units run in
// parallel (a pipeline, as the render driver's tiles) and are merged
// strictly in unit order, so the image is bit-identical for any thread
// count.
//
// Normalisation of the light-tracing splats: pbrt-v3 divides them by spp,
// which is exact when the film's sample bounds are the full frame (box
// filter of radius 0.5, no crop). The importance We is normalised over the
// full frame while light subpaths are traced once per sample taken, so we
// divide by the number of light subpaths per full-frame pixel instead:
// (samples taken) / (full-frame pixels). That equals pbrt-v3 where pbrt-v3
// is exact and stays unbiased with crop windows, pixelbounds and wide
// filters.
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <cstdio>
#include <mutex>

#include "image/image_io.h"
#include "integrators/bdpt.h"
#include "integrators/splat_list.h"
#include "util/recycling_pool.h"
#include "render/render.h"

namespace lsc {
namespace {

using bdpt::Vertex;

// Index of strategy (s, t) among the debug buffers (pbrt-v3's BufferIndex).
int BufferIndex(int s, int t) {
  int above = s + t - 2;
  return s + above * (5 + above) / 2;
}

class BDPTIntegrator : public Integrator {
 public:
  BDPTIntegrator(int maxDepth, bool visualizeStrategies, bool visualizeWeights, std::vector<int> pixelBounds,
                 bool powerLightSampling, bool powerHeuristic)
      : maxDepth(maxDepth), visualizeStrategies(visualizeStrategies), visualizeWeights(visualizeWeights),
        pixelBounds(std::move(pixelBounds)), powerLightSampling(powerLightSampling),
        powerHeuristic(powerHeuristic) {}

  void Li(const RayDifferential &, const Scene &, Sampler &, MemoryArena &, GroupRadiance *, int) const override {}
  bool HasCustomRender() const override { return true; }
  void Render(const Scene &scene, LightGroupFilm &film, const RenderOptions &opts) override;

  int maxDepth;
  bool visualizeStrategies, visualizeWeights;
  std::vector<int> pixelBounds;  // x0 x1 y0 y1, empty = all
  bool powerLightSampling, powerHeuristic;
};

struct Unit {
  Bounds2i bounds;
  uint64_t cloneSeed;
};

struct UnitResult {
  size_t unit = 0;  // index into the units
  LightGroupFilm::Tile tile;
  SplatList splats, strategies;
  int64_t samples = 0;
};

void BDPTIntegrator::Render(const Scene &scene, LightGroupFilm &film, const RenderOptions &opts) {
  const Camera &camera = *scene.camera;
  SceneBuildContext &ctx = *scene.ctx;
  const SourceSpan where = scene.desc ? scene.desc->integrator.span : SourceSpan{};
  if (scene.lights.empty()) return;
  bdpt::LightSampling ls(scene, powerLightSampling);
  if (!ls.Valid()) {
    ctx.Warning(where, "bdpt: no light emits any power; the image is black");
    return;
  }
  if (!camera.SupportsImportance())
    ctx.Warning(where, "bdpt: this camera has no importance function (pbrt-v3 supports only \"perspective\"); "
                       "light-tracing (t = 1) strategies are left out of the MIS");

  const Bounds2i sampleBounds = film.SampleBounds();
  Bounds2i bounds = sampleBounds;
  if (pixelBounds.size() == 4) {
    bounds.pMin = {std::max(bounds.pMin.x, pixelBounds[0]), std::max(bounds.pMin.y, pixelBounds[2])};
    bounds.pMax = {std::min(bounds.pMax.x, pixelBounds[1]), std::min(bounds.pMax.y, pixelBounds[3])};
    if (bounds.Width() <= 0 || bounds.Height() <= 0) {
      ctx.Error(where, "Degenerate \"pixelbounds\" specified.");
      return;
    }
  }

  // Units: 16-pixel strips of 16x16 tiles over the sample bounds.
  const int tileSize = 16;
  const int ntx = (sampleBounds.Width() + tileSize - 1) / tileSize;
  std::vector<Unit> units;
  for (int y = bounds.pMin.y; y < bounds.pMax.y; ++y) {
    int ty = (y - sampleBounds.pMin.y) / tileSize;
    for (int tx = 0; tx < ntx; ++tx) {
      int x0 = std::max(sampleBounds.pMin.x + tx * tileSize, bounds.pMin.x);
      int x1 = std::min(sampleBounds.pMin.x + (tx + 1) * tileSize, bounds.pMax.x);
      if (x0 >= x1) continue;
      units.push_back({{{x0, y}, {x1, y + 1}}, uint64_t(ty * ntx + tx) + 1});
    }
  }

  const Sampler &proto = *scene.sampler;
  const int64_t spp = proto.samplesPerPixel;
  const SampleRange range = opts.sampleRange.active ? opts.sampleRange.range : SampleRange{0, spp};
  const float raySpread = 1 / std::sqrt(float(spp));
  const int halves = film.NumHalves();
  const Bounds2i &cropped = film.CroppedPixelBounds();
  const float maxLum = film.Params().maxSampleLuminance;
  const bool visualize = visualizeStrategies || visualizeWeights;
  const int bufferCount = (1 + maxDepth) * (6 + maxDepth) / 2;
  const int nPixels = cropped.Width() * cropped.Height();
  SplatImage splatImage(halves, film.NumGroups(), nPixels);
  SplatImage strategyImage(1, visualize ? bufferCount : 0, visualize ? nPixels : 0);

  // A pipeline (as the render driver's tiles): units are rendered in
  // parallel and merged one after the other in unit order as they finish,
  // with a bounded number in flight. (Waves of units with a merge between
  // them left one thread waiting at every wave's end.)
  const int concurrency = std::max(1, tbb::this_task_arena::max_concurrency());
  const size_t tokens = size_t(std::max(16, 4 * concurrency));
  RecyclingPool<UnitResult> pool;
  size_t next = 0, merged = 0;
  int64_t totalSamples = 0;
  int lastPercent = -1;
  auto take = [&](tbb::flow_control &fc) -> UnitResult * {
    if (next >= units.size()) {
      fc.stop();
      return nullptr;
    }
    UnitResult *r = pool.Acquire();
    r->unit = next++;
    return r;
  };
  auto render = [&](UnitResult *r) {
    UnitResult &res = *r;
    const Unit &unit = units[res.unit];
    film.InitTile(unit.bounds, &res.tile);
    res.splats.Clear();
    res.strategies.Clear();
    res.samples = 0;
    MemoryArena arena;
    std::vector<Vertex> cameraVertices(size_t(maxDepth) + 2), lightVertices(size_t(maxDepth) + 1);
    GroupRadiance L, Lpath;
    std::unique_ptr<Sampler> sampler = proto.Clone(unit.cloneSeed);
    for (int x = unit.bounds.pMin.x; x < unit.bounds.pMax.x; ++x) {
      Point2i pixel{x, unit.bounds.pMin.y};
      sampler->StartPixel(pixel);
      if (range.begin >= range.end) continue;
      if (range.begin > 0) sampler->SetSampleNumber(range.begin);
      do {
        const int half = SampleHalf(sampler->CurrentSampleNumber(), sampler->samplesPerPixel, halves);
        Vec2f j = sampler->Get2D();
        Vec2f pFilm(float(pixel.x) + j.x, float(pixel.y) + j.y);
        int nCamera = bdpt::GenerateCameraSubpath(scene, *sampler, arena, maxDepth + 2, camera, pFilm, raySpread,
                                                  cameraVertices.data());
        int nLight = bdpt::GenerateLightSubpath(scene, *sampler, arena, maxDepth + 1, cameraVertices[0].time(), ls,
                                                lightVertices.data());
        L.Clear();
        for (int t = 1; t <= nCamera; ++t) {
          for (int s = 0; s <= nLight; ++s) {
            int depth = t + s - 2;
            if ((s == 1 && t == 1) || depth < 0 || depth > maxDepth) continue;
            Vec2f pSplat = pFilm;
            float misWeight = 0;
            Lpath.Clear();
            Spectrum total = bdpt::ConnectBDPT(scene, lightVertices.data(), cameraVertices.data(), s, t, ls, camera,
                                               sampleBounds, *sampler, &pSplat, t == 1 ? &Lpath : &L, &misWeight,
                                               powerHeuristic);
            if (visualize && !total.IsBlack()) {
              Spectrum value = visualizeWeights ? total : (misWeight == 0 ? Spectrum(0.f) : total / misWeight);
              uint32_t pix;
              if (SplatPixel(cropped, pSplat, &pix)) res.strategies.Add(pix, BufferIndex(s, t), 0, value);
            }
            if (t == 1 && !total.IsBlack()) {
              float y = total.Luminance();
              if (total.HasNaN() || std::isinf(y) || y < -1e-5f) continue;
              float clamp = (std::isfinite(maxLum) && y > maxLum) ? maxLum / y : 1.f;
              uint32_t pix;
              if (!SplatPixel(cropped, pSplat, &pix)) continue;
              for (auto &e : Lpath.entries) res.splats.Add(pix, e.group, half, e.L * clamp);
            }
          }
        }
        Spectrum total = L.Total();
        float y = total.Luminance();
        if (total.HasNaN() || y < -1e-5f || std::isinf(y)) L.Clear();  // as the render driver
        res.tile.AddSample(pFilm, L, half);
        arena.Reset();
        ++res.samples;
      } while (sampler->StartNextSample() && sampler->CurrentSampleNumber() < range.end);
    }
    return r;
  };
  auto merge = [&](UnitResult *r) {
    // unit order: deterministic sums
    film.MergeTile(r->tile);
    splatImage.Merge(r->splats);
    strategyImage.Merge(r->strategies);
    totalSamples += r->samples;
    ++merged;
    if (!opts.quiet) {
      int percent = int(100 * merged / units.size());
      if (percent != lastPercent) std::fprintf(stderr, "\rRendering (bdpt): %3d%%", percent);
      lastPercent = percent;
    }
    pool.Release(r);
  };
  tbb::parallel_pipeline(tokens, tbb::make_filter<void, UnitResult *>(tbb::filter_mode::serial_in_order, take) &
                                     tbb::make_filter<UnitResult *, UnitResult *>(tbb::filter_mode::parallel, render) &
                                     tbb::make_filter<UnitResult *, void>(tbb::filter_mode::serial_in_order, merge));
  if (!opts.quiet) std::fprintf(stderr, "\n");

  // Light subpaths per full-frame pixel, per half (see the file comment).
  const double fullArea = double(film.Params().xResolution) * double(film.Params().yResolution);
  const double sampledArea = double(bounds.Area());
  std::vector<float> halfScale(static_cast<size_t>(halves), 0.f);
  for (int h = 0; h < halves; ++h) {
    double nh = halves == 1 ? double(spp) : double(h == 0 ? (spp + 1) / 2 : spp / 2);
    halfScale[size_t(h)] = nh > 0 ? float(double(film.Params().scale) * fullArea / (nh * sampledArea)) : 0.f;
  }
  if (opts.sampleRange.active)
    splatImage.StoreInto(&film.Image(), halfScale);
  else
    splatImage.AddTo(&film.Image(), halfScale, true);

  if (visualize) {
    // One image per strategy, named as pbrt-v3 names them, in the working
    // directory; the value is the splat sum over spp (box filter, as pbrt-v3).
    ctx.Warning(where, "bdpt: writing per-strategy images bdpt_dDD_sSS_tTT.exr to the working directory");
    LightGroupImage sums(cropped.Width(), cropped.Height(), std::vector<LightGroup>(size_t(bufferCount)), 1);
    sums.SetUnitWeights(0);
    strategyImage.AddTo(&sums, {1.f / float(spp)}, false);
    for (int depth = 0; depth <= maxDepth; ++depth)
      for (int s = 0; s <= depth + 2; ++s) {
        int t = depth + 2 - s;
        if (t == 0 || (s == 1 && t == 1)) continue;
        Image img(cropped.Width(), cropped.Height(), 3);
        img.fullWidth = film.Params().xResolution;
        img.fullHeight = film.Params().yResolution;
        img.originX = cropped.pMin.x;
        img.originY = cropped.pMin.y;
        const float *src = sums.Sum(0, BufferIndex(s, t));
        for (size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = src[i];
        char name[64];
        std::snprintf(name, sizeof name, "bdpt_d%02d_s%02d_t%02d.exr", depth, s, t);
        std::string error;
        if (!WriteImage(name, img, &error)) ctx.Error(where, "bdpt: " + error);
      }
  }
}

std::unique_ptr<Integrator> CreateBDPT(const TextureParams &tp, const Scene &) {
  int maxDepth = BoundedMaxDepth(tp, tp.GetInt("maxdepth", 5), "bdpt");
  bool visualizeStrategies = tp.GetBool("visualizestrategies", false);
  bool visualizeWeights = tp.GetBool("visualizeweights", false);
  if ((visualizeStrategies || visualizeWeights) && maxDepth > 5) {
    tp.Warning("visualizestrategies/visualizeweights was enabled, limiting maxdepth to 5");
    maxDepth = 5;
  }
  if (maxDepth < 0) {
    tp.Warning("\"maxdepth\" must be >= 0; using 0");
    maxDepth = 0;
  }
  std::vector<int> pb = tp.params.GetInts("pixelbounds");
  if (!pb.empty() && pb.size() != 4) {
    tp.Error("Expected four values for \"pixelbounds\" parameter. Got " + std::to_string(pb.size()) + ".");
    pb.clear();
  }
  // bdpt's MIS weights need the light choice's probability for light
  // subpaths that are traced before any camera vertex exists (and for the
  // s = 1 connections and t = 0 hits they are weighed against), so the
  // choice is position-independent here, as in pbrt-v4's BDPT: "spatial"
  // and "bvh" are served by "power".
  std::string strategy = tp.GetString("lightsamplestrategy", "power");
  LightSampleStrategy kind = LightSampleStrategy::Power;
  if (!FindLightSampleStrategy(strategy, &kind)) {
    tp.Error("light sample distribution type \"" + strategy + "\" unknown. Using \"power\".");
    kind = LightSampleStrategy::Power;
  }
  bool power = kind != LightSampleStrategy::Uniform;
  switch (kind) {
    case LightSampleStrategy::Uniform:
    case LightSampleStrategy::Power: break;
    case LightSampleStrategy::Spatial:
      tp.ctx.Note(tp.where, "lightsamplestrategy \"spatial\" is served by \"power\" in lsc's bdpt (pbrt-v3 looks it "
                            "up at the camera position, which is one fixed distribution too)");
      break;
    case LightSampleStrategy::BVH:
      tp.ctx.Note(tp.where, "lightsamplestrategy \"bvh\" is served by \"power\" in lsc's bdpt (its MIS weighs "
                            "light subpaths by one position-independent light choice; path and volpath use the BVH)");
      break;
  }
  // lsc extension: "string misheuristic" "balance" (pbrt-v3's code) | "power".
  std::string heuristic = tp.GetString("misheuristic", "balance");
  if (heuristic != "balance" && heuristic != "power") {
    tp.Error("\"misheuristic\" must be \"balance\" or \"power\"; using \"balance\"");
    heuristic = "balance";
  }
  return std::make_unique<BDPTIntegrator>(maxDepth, visualizeStrategies, visualizeWeights, std::move(pb), power,
                                          heuristic == "power");
}

LSC_REGISTER_PLUGIN(IntegratorRegistry, "bdpt", CreateBDPT);

}  // namespace
}  // namespace lsc
