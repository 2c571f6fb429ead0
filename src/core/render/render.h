// The render driver: SceneDescription -> LightGroupImage.
//
// Tiles of 16x16 pixels are rendered in parallel (TBB); each tile uses a
// sampler clone seeded by (seed, tile index) and splats into its own film
// tile. Tiles are merged into the film one at a time in tile order (a TBB
// pipeline with a serial in-order merge stage and a few tiles in flight), so
// the image is bit-identical for any number of threads.
//
// Bounded film memory (auto-tiling to disk): when the whole film (groups x
// halves x pixels) would exceed RenderOptions::filmMemoryBytes and the
// caller passes a FilmRowSink, the film keeps only a rolling window of rows
// (a horizontal band) and hands each row to the sink once no tile still to
// come reaches it through the filter. Tiles are merged in tile order, one at
// a time, in both modes (a pipeline: tiles render in parallel, merge in
// order), so a pixel receives its tiles' sums in the same order whatever
// the window and the thread count: banded and whole-film renders are
// bit-identical, and every camera sample is taken exactly once.
#pragma once
#include <cstdint>
#include <string>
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
  std::string progressTitle; // the progress bar's title ("" = "Rendering")
  bool haveCrop = false;     // crop overrides Film "cropwindow"
  float crop[4] = {0, 1, 0, 1};
  bool halves = false;       // keep two half-sample estimates (first / second half of each pixel's samples)
  // A part of the render (--sample-range): only units [A, B) of the
  // integrator's split unit (Integrator::SplitUnits), or part i of n. The
  // image then holds that part's accumulators, both halves, and its
  // RenderPart; a range past the render's units is an error.
  SampleRangeRequest sampleRange;
  // pbrt-v3's behaviour (--permissive): render even when the scene has
  // errors (each was reported; the builder substituted a default). Off, a
  // scene with an error is not rendered (RenderStats::rendered is false).
  bool permissive = false;
  // Per SceneDescription::lights index, empty = all 1: multiplies emitted
  // power (verification renders). A light with scale 0 is left out.
  std::vector<float> lightScale;
  // Budget for the film's accumulation buffers (bytes; 0 = unlimited).
  // Over it, a render given a FilmRowSink is banded (see above); one that
  // cannot be (no sink, or an integrator with its own Render() that splats
  // to arbitrary pixels) keeps the whole film and warns.
  size_t filmMemoryBytes = kDefaultFilmMemoryBytes;
  static constexpr size_t kDefaultFilmMemoryBytes = size_t(1024) << 20;
  // Said in that warning when there is no sink: why the caller needs the
  // whole film (e.g. the LSC fits all group buffers at once).
  std::string wholeFilmReason;
};

// Receives the rows of a banded render, each row once, in increasing y.
class FilmRowSink {
 public:
  virtual ~FilmRowSink() = default;
  // Before the first row. `shape` is the film's window: its width, groups,
  // halves, fullWidth/fullHeight, originX/originY, samplesPerPixel and seed
  // describe the image, which has `height` rows (its own rows do not).
  virtual bool Begin(const LightGroupImage &shape, int height, std::string *error) = 0;
  // Image rows [y, y + n) (row 0 = the crop's top row) are final; they are
  // rows [windowRow, windowRow + n) of `window`.
  virtual bool Rows(const LightGroupImage &window, int windowRow, int y, int n, std::string *error) = 0;
};

struct RenderStats {
  double seconds = 0, samplesPerSecond = 0;
  double renderCpuSeconds = 0;  // CPU time (all threads) of the render phase, scene build excluded
  int64_t rays = 0, cameraSamples = 0;
  size_t peakRSSBytes = 0;
  double buildSeconds = 0;
  int warnings = 0, errors = 0;  // diagnostics of the parse and the build
  bool rendered = false;         // false: errors (not --permissive), or the film does not fit
  bool renderable = false;       // false: no camera, sampler or integrator, or the film does not
                                 // fit (--permissive cannot help)
  // Relative standard error of a factor the whole image carries
  // (Integrator::ImageScaleRelativeError: MLT's normalisation), 0 if none.
  double imageScaleRelativeError = 0;
  // The film: its shape, what the whole film takes, what was held.
  int filmWidth = 0, filmHeight = 0, filmGroups = 0, filmHalves = 0;
  size_t fullFilmBytes = 0;   // groups x halves x pixels, sums and weights
  size_t filmBytes = 0;       // the window actually held (= fullFilmBytes unless banded)
  size_t tileBufferBytes = 0; // tiles in flight (rendered, not yet merged), at most
  size_t filmBudgetBytes = 0;
  bool banded = false;
  int windowRows = 0;         // banded: rows held at once
  int bandFlushes = 0;        // banded: times rows went to the sink
  std::string sinkError;      // the sink's error, if it failed (the render stopped)
};

// Render the scene. With `sink` and a film over the budget the render is
// banded: rows go to the sink and the returned image has no rows (only its
// shape and metadata); otherwise the returned image is the whole film.
LightGroupImage Render(const SceneDescription &desc, const RenderOptions &options, RenderStats *stats = nullptr,
                       FilmRowSink *sink = nullptr);

// One line (no newline) on the film's memory: its storage (groups x halves x
// pixels), whether and how it was banded, the peak RSS. Printed after a render.
std::string FilmMemoryReport(const RenderStats &stats);

// User + system CPU seconds of this process so far (all threads).
double ProcessCpuSeconds();
// Peak resident set size of this process (VmHWM), 0 if unknown.
size_t PeakRSSBytes();

}  // namespace lsc
