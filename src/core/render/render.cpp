#include "render/render.h"

#include <sys/resource.h>
#include <unistd.h>
#include <tbb/global_control.h>
#include <tbb/parallel_pipeline.h>
#include <tbb/task_arena.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <thread>

#include "integrator/integrator.h"
#include "scene/scene_builder.h"
#include "util/memory_limit.h"
#include "util/recycling_pool.h"

namespace lsc {

// Rays Embree would abort on, skipped by Scene::Intersect(P): one warning per
// statement to blame (scene/ray_blame.h), most rays first, the first
// RepeatLimiter::kShown in full and the rest summed up in one line.
static void WarnInvalidRays(const Scene &scene, const SceneDescription &desc, SceneBuildContext &ctx) {
  const std::vector<Scene::InvalidRayCount> blame = scene.InvalidRaysByBlame();
  const std::string what = " with a NaN or infinite origin or direction (or beyond Embree's range, 1.8e18) were "
                           "skipped";
  int64_t restRays = 0;
  size_t rest = 0, shown = 0;
  for (const Scene::InvalidRayCount &b : blame) {
    if (shown == size_t(RepeatLimiter::kShown)) {
      restRays += b.rays, ++rest;
      continue;
    }
    ++shown;
    const std::string n = WithThousands(b.rays);
    if (b.kind == RayBlame::kShape && size_t(b.index) < desc.shapes.size()) {
      ctx.Warning(desc.shapes[size_t(b.index)].span, n + " rays from this shape's surface" + what +
                                                         " (degenerate or huge geometry); those samples lose light");
    } else if (b.kind == RayBlame::kLight && size_t(b.index) < desc.lights.size()) {
      ctx.Warning(desc.lights[size_t(b.index)].span, n + " rays to or from this light" + what +
                                                         " (a degenerate or far-away light); those samples lose light");
    } else if (b.kind == RayBlame::kCamera) {
      ctx.Warning(desc.camera.span, n + " camera rays" + what +
                                        " (the camera's position or lens is degenerate or too far away); those samples "
                                        "are black");
    } else {
      ctx.Warning(SourceSpan{}, n + " rays" + what + " (degenerate geometry or light); those samples lose light");
    }
  }
  if (rest > 0)
    ctx.Warning(SourceSpan{}, WithThousands(restRays) + " more rays" + what + ", from " + WithThousands(int64_t(rest)) +
                                  " more statements like the above");
}

double ProcessCpuSeconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) + 1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

size_t PeakRSSBytes() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return size_t(std::strtoull(line.c_str() + 6, nullptr, 10)) * 1024;
  return 0;
}

namespace {

// pbrt-v3-like progress bar on stderr: [+++++    ] (elapsed|eta). Redrawn
// in place only on a terminal: into a log file or a pipe (CI, a farm's
// job log) it writes its final line once, not a line every 250 ms.
class ProgressBar {
 public:
  ProgressBar(int64_t total, const std::string &title, bool quiet)
      : total_(total), title_(title), quiet_(quiet), terminal_(isatty(STDERR_FILENO) == 1) {
    start_ = std::chrono::steady_clock::now();
    if (!quiet_ && terminal_) thread_ = std::thread([this] { Run(); });
  }
  ~ProgressBar() { Done(); }
  void Update(int64_t n = 1) { done_.fetch_add(n, std::memory_order_relaxed); }
  void Done() {
    if (quiet_ || finished_) return;
    {
      std::lock_guard<std::mutex> l(m_);
      finished_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
    Print(true);
    std::fprintf(stderr, "\n");
  }

 private:
  void Run() {
    std::unique_lock<std::mutex> l(m_);
    while (!finished_) {
      cv_.wait_for(l, std::chrono::milliseconds(250));
      if (!finished_) Print(false);
    }
  }
  void Print(bool final) {
    int64_t d = final ? total_ : done_.load();
    double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int width = 40;
    int plus = total_ > 0 ? int(double(width) * double(d) / double(total_)) : width;
    std::string bar(size_t(plus), '+');
    bar.resize(width, ' ');
    double eta = d > 0 ? elapsed * double(total_ - d) / double(d) : 0;
    std::fprintf(stderr, "%s%s: [%s] %lld/%lld (%.1fs|%.1fs)  ", terminal_ ? "\r" : "", title_.c_str(), bar.c_str(),
                 (long long)d, (long long)total_, elapsed, final ? 0.0 : eta);
    std::fflush(stderr);
  }
  int64_t total_;
  std::string title_;
  bool quiet_, terminal_;
  std::atomic<int64_t> done_{0};
  std::chrono::steady_clock::time_point start_;
  std::thread thread_;
  std::mutex m_;
  std::condition_variable cv_;
  bool finished_ = false;
};

struct TileJob {
  Bounds2i bounds;
  int index;
};

// How the tile renderer holds the film: the whole image, or a window of
// `windowRows` rows that slides down and streams finished rows to `sink`.
struct FilmPlan {
  bool banded = false;
  int windowRows = 0;
  FilmRowSink *sink = nullptr;
};

constexpr int kTileSize = 16;

// Tiles of the sample bounds, in the order they are merged (row-major).
std::vector<TileJob> MakeTiles(const LightGroupFilm &film) {
  Bounds2i sb = film.SampleBounds();
  int ntx = (sb.Width() + kTileSize - 1) / kTileSize, nty = (sb.Height() + kTileSize - 1) / kTileSize;
  std::vector<TileJob> tiles;
  if (ntx <= 0 || nty <= 0) return tiles;
  tiles.reserve(size_t(ntx) * size_t(nty));
  for (int ty = 0; ty < nty; ++ty)
    for (int tx = 0; tx < ntx; ++tx) {
      TileJob j;
      j.bounds.pMin = {sb.pMin.x + tx * kTileSize, sb.pMin.y + ty * kTileSize};
      j.bounds.pMax = {std::min(j.bounds.pMin.x + kTileSize, sb.pMax.x), std::min(j.bounds.pMin.y + kTileSize, sb.pMax.y)};
      j.index = ty * ntx + tx;
      tiles.push_back(j);
    }
  return tiles;
}

// The most image rows one tile row reaches through the filter: the smallest
// window a banded film can have.
int MinWindowRows(const LightGroupFilm &film) {
  Bounds2i sb = film.SampleBounds();
  int most = 0;
  for (int y = sb.pMin.y; y < sb.pMax.y; y += kTileSize) {
    int y0, y1;
    film.TileRows(y, std::min(y + kTileSize, sb.pMax.y), &y0, &y1);
    most = std::max(most, y1 - y0);
  }
  return std::max(most, 1);
}

int Parallelism() {
  return std::max<int>(1, int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
}
// Enough that a slow tile holding up the in-order merge rarely idles a thread.
int TilesInFlight() { return std::max(16, 4 * Parallelism()); }

// One tile in flight: rendered in parallel, merged in tile order.
struct TileWork {
  TileJob job;
  LightGroupFilm::Tile tile;
  int64_t samples = 0;
};

// `range`: the sample indices of every pixel to take (all of them, or a
// part's, --sample-range); sample i is the same in both (samplers are
// functions of seed, pixel and sample index).
void RenderTile(const Scene &scene, const Integrator &integrator, const LightGroupFilm &film, SampleRange range,
                TileWork *w) {
  const TileJob &job = w->job;
  const Sampler &proto = *scene.sampler;
  const float rayDiffScale = std::max(.125f, 1 / std::sqrt(float(proto.samplesPerPixel)));
  const int halves = film.NumHalves() > 1 ? 2 : 1;
  MemoryArena arena;
  GroupRadiance L;
  L.entries.reserve(16);
  LightGroupFilm::Tile &tile = w->tile;
  film.InitTile(job.bounds, &tile);
  std::unique_ptr<Sampler> sampler = proto.Clone(uint64_t(job.index) + 1);
  const bool usesLens = scene.camera->UsesLensSample();
  int64_t n = 0;
  for (int y = job.bounds.pMin.y; y < job.bounds.pMax.y; ++y)
    for (int x = job.bounds.pMin.x; x < job.bounds.pMax.x; ++x) {
      Point2i pixel{x, y};
      sampler->StartPixel(pixel);
      if (range.begin >= range.end) continue;
      if (range.begin > 0) sampler->SetSampleNumber(range.begin);
      do {
        CameraSample cs;
        Vec2f j = sampler->Get2D();
        cs.pFilm = Vec2f(float(x) + j.x, float(y) + j.y);
        cs.time = sampler->Get1D();
        if (usesLens) cs.pLens = sampler->Get2D();
        else sampler->Skip2D();  // a pinhole: the same dimensions, not computed
        RayDifferential ray;
        float wt = scene.camera->GenerateRayDifferential(cs, &ray);
        BlameCameraRay();
        ray.medium = scene.cameraMedium;
        ray.ScaleDifferentials(rayDiffScale);
        L.Clear();
        if (wt > 0) {
          integrator.Li(ray, scene, *sampler, arena, &L);
          if (wt != 1) L.Scale(wt);
          Spectrum total = L.Total();
          float lum = total.Luminance();
          if (total.HasNaN() || lum < -1e-5f || std::isinf(lum)) L.Clear();  // pbrt-v3 drops such samples
        }
        const int half = SampleHalf(sampler->CurrentSampleNumber(), sampler->samplesPerPixel, halves);
        tile.AddSample(cs.pFilm, L, half);
        arena.Reset();
        ++n;
      } while (sampler->StartNextSample() && sampler->CurrentSampleNumber() < range.end);
    }
  w->samples = n;
}

// Renders every tile once. A pipeline: tiles are taken in order, rendered
// in parallel, and merged one at a time in the same order (serial_in_order),
// so each pixel sums its tiles in tile order whatever the thread count or
// the film's window. Banded: before a tile is merged, rows above the first
// row its tile row reaches are final (later tiles start no higher); when the
// tile would not fit in the window, those rows go to the sink and the
// window slides down to that row.
bool RenderTiles(const Scene &scene, const Integrator &integrator, LightGroupFilm &film, const RenderOptions &opts,
                 const FilmPlan &plan, std::atomic<int64_t> *cameraSamples, RenderStats *stats, std::string *error) {
  std::vector<TileJob> tiles = MakeTiles(film);
  const SampleRange range = opts.sampleRange.active ? opts.sampleRange.range
                                                    : SampleRange{0, scene.sampler ? scene.sampler->samplesPerPixel : 0};
  const int H = film.CroppedPixelBounds().Height();
  std::string sinkError;          // written by the merge stage only
  std::atomic<bool> failed{false};  // read by the input stage
  int flushes = 0;
  auto flush = [&](int y1) {
    const int y0 = film.WindowY0();
    if (y1 <= y0 || failed) return;
    if (!plan.sink->Rows(film.Image(), 0, y0, y1 - y0, &sinkError)) {
      if (sinkError.empty()) sinkError = "the film's row sink failed";
      failed = true;
    }
    ++flushes;
    film.SlideWindow(y1);
  };
  if (!tiles.empty() && scene.sampler) {
    ProgressBar progress(int64_t(tiles.size()), opts.progressTitle.empty() ? "Rendering" : opts.progressTitle,
                         opts.quiet);
    const int tokens = TilesInFlight();
    RecyclingPool<TileWork> pool;
    size_t next = 0;
    tbb::parallel_pipeline(
        size_t(tokens),
        tbb::make_filter<void, TileWork *>(tbb::filter_mode::serial_in_order,
                                           [&](tbb::flow_control &fc) -> TileWork * {
                                             if (next >= tiles.size() || failed) {
                                               fc.stop();
                                               return nullptr;
                                             }
                                             TileWork *w = pool.Acquire();
                                             w->job = tiles[next++];
                                             return w;
                                           }) &
            tbb::make_filter<TileWork *, TileWork *>(tbb::filter_mode::parallel,
                                                     [&](TileWork *w) {
                                                       RenderTile(scene, integrator, film, range, w);
                                                       return w;
                                                     }) &
            tbb::make_filter<TileWork *, void>(tbb::filter_mode::serial_in_order, [&](TileWork *w) {
              if (!failed) {
                if (plan.banded) {
                  int y0, y1;
                  film.TileRows(w->job.bounds.pMin.y, w->job.bounds.pMax.y, &y0, &y1);
                  if (y1 > film.WindowY0() + film.Image().Height()) flush(y0);
                }
                if (!failed) film.MergeTile(w->tile);
              }
              cameraSamples->fetch_add(w->samples, std::memory_order_relaxed);
              progress.Update();
              pool.Release(w);
            }));
    progress.Done();
    if (stats) {
      size_t most = 0;
      for (auto &w : pool.Items())
        most = std::max(most, LightGroupImage::BytesFor(w->tile.PixelBounds().Width(), w->tile.PixelBounds().Height(),
                                                        film.NumGroups(), film.NumHalves()));
      stats->tileBufferBytes = most * pool.Items().size();
    }
  }
  if (plan.banded) flush(H);
  if (stats) stats->bandFlushes = flushes;
  if (failed) {
    *error = sinkError;
    return false;
  }
  return true;
}

int64_t CountErrors(const std::vector<Diagnostic> &diagnostics) {
  int64_t n = 0;
  for (const Diagnostic &d : diagnostics) n += d.severity == Diagnostic::Severity::Error;
  return n;
}

std::string MiB(size_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f MiB", double(bytes) / double(1 << 20));
  return buf;
}

std::string FilmShape(int groups, int halves, int w, int h) {
  return std::to_string(groups) + " group" + (groups == 1 ? "" : "s") + " x " + std::to_string(halves) + (halves == 1 ? " half" : " halves") + " x " + std::to_string(w) + "x" + std::to_string(h) + " px";
}

// What the whole film (every row, group and half) takes.
size_t FullFilmBytes(LightGroupFilm &film) {
  const LightGroupImage &shape = film.Image();
  return LightGroupImage::BytesFor(shape.Width(), film.CroppedPixelBounds().Height(), shape.NumGroups(),
                                   shape.NumHalves());
}

BuildOptions SceneBuildOptions(const RenderOptions &opts) {
  BuildOptions bo;
  bo.quiet = opts.quiet;
  bo.quick = opts.quick;
  bo.lightScale = opts.lightScale;
  bo.sppOverride = opts.sppOverride > 0 ? opts.sppOverride : (opts.quick ? 1 : -1);
  bo.seed = opts.seed;
  bo.haveCrop = opts.haveCrop;
  for (int i = 0; i < 4; ++i) bo.crop[i] = opts.crop[i];
  return bo;
}

// The scene's integrator by name. One lsc lacks falls back to "path" with
// the scene's parameters (maxdepth, which all of them have, is kept; the
// rest are not reported as unused: they belong to the other integrator).
std::unique_ptr<Integrator> CreateIntegrator(const Entity &ie, const Scene &scene, SceneBuildContext &ctx) {
  const std::string type = ie.type.empty() ? "path" : ie.type;
  const IntegratorFactory *f = IntegratorRegistry::Instance().Find(type);
  const bool supported = f != nullptr;
  if (!supported) {
    ctx.Warning(ie.span, "integrator \"" + type + "\" is not supported yet; using \"path\" with its maxdepth");
    f = IntegratorRegistry::Instance().Find("path");
  }
  std::unique_ptr<Integrator> integrator;
  if (f) {
    TextureParams tp(ie.params, ctx, ie.span);
    integrator = (*f)(tp, scene);
  }
  if (supported) WarnUnusedParameters(ie.params, ctx);
  else ie.params.MarkAllUsed();
  return integrator;
}

// How the film is held: whole, or banded (a window of rows streamed to the
// sink) when it is over the memory budget and the render allows it. Warns
// when it is over the budget but must stay whole.
FilmPlan PlanFilm(LightGroupFilm &film, const Integrator &integrator, const Entity &ie,
                  const RenderOptions &opts, FilmRowSink *sink, SceneBuildContext &ctx) {
  FilmPlan plan;
  const LightGroupImage &shape = film.Image();  // groups, halves, width: no rows yet
  const int H = film.CroppedPixelBounds().Height();
  const size_t fullBytes = FullFilmBytes(film);
  const size_t budget = opts.filmMemoryBytes;
  if (budget == 0 || fullBytes <= budget) return plan;
  const std::string needs = "the film needs " + MiB(fullBytes) + " (" +
                            FilmShape(shape.NumGroups(), shape.NumHalves(), shape.Width(), H) +
                            "), over the film memory budget of " + MiB(budget) + " (--film-memory)";
  if (integrator.HasCustomRender()) {
    ctx.Warning(ie.span, needs + ", but integrator \"" + (ie.type.empty() ? std::string("path") : ie.type) +
                             "\" splats light paths to arbitrary pixels and keeps the whole film in memory");
    return plan;
  }
  if (!sink) {
    ctx.Warning(SourceSpan{}, needs + ", but " +
                                  (opts.wholeFilmReason.empty() ? std::string("this command needs the whole film in memory")
                                                                : opts.wholeFilmReason) +
                                  ": keeping it whole");
    return plan;
  }
  const size_t rowBytes = LightGroupImage::BytesFor(shape.Width(), 1, shape.NumGroups(), shape.NumHalves());
  const int minRows = MinWindowRows(film);
  int rows = int(std::min<size_t>(budget / rowBytes, size_t(H)));
  if (rows < minRows) {
    ctx.Warning(SourceSpan{}, "film memory budget of " + MiB(budget) + " holds " + std::to_string(rows) +
                                  " rows; the filter and 16-pixel tiles need a window of at least " +
                                  std::to_string(minRows) + " rows (" + MiB(rowBytes * size_t(minRows)) +
                                  "): using that");
    rows = minRows;
  }
  if (rows < H) {
    plan.banded = true;
    plan.windowRows = rows;
    plan.sink = sink;
  }
  return plan;
}

// A part of the render (--sample-range): the integrator's split unit and
// the part's units in it, written back into opts as explicit units. False,
// with an error, for a range past the render's units.
bool ResolveSampleRange(const Integrator &integrator, const Scene &scene, RenderOptions *opts, RenderPart *part,
                        SceneBuildContext &ctx) {
  *part = integrator.SplitUnits(scene, *opts);
  const SampleRange r = opts->sampleRange.Resolve(part->total);
  part->ranges = {r};
  opts->sampleRange.byPart = false;
  opts->sampleRange.range = r;
  if (r.end <= part->total) return true;
  ctx.Error(SourceSpan{}, "--sample-range " + FormatRanges({r}) + " reaches past the render's " +
                              std::to_string(part->total) + " " + part->unit + " (0:" + std::to_string(part->total) + ")");
  return false;
}

// A film that cannot fit in this machine's memory fails before the render,
// with the number, not with a bad_alloc (or a segfault) during it.
bool FilmFits(LightGroupFilm &film, const FilmPlan &plan, const RenderOptions &opts, const Integrator &integrator,
              const SceneDescription &desc, SceneBuildContext &ctx) {
  const LightGroupImage &shape = film.Image();
  const int H = film.CroppedPixelBounds().Height();
  const size_t held = plan.banded ? LightGroupImage::BytesFor(shape.Width(), plan.windowRows, shape.NumGroups(),
                                                              shape.NumHalves())
                                  : FullFilmBytes(film);
  std::string why;
  if (CheckFitsInMemory(held, "the film (" + FilmShape(shape.NumGroups(), shape.NumHalves(), shape.Width(), H) +
                                  (plan.banded ? ", a window of " + std::to_string(plan.windowRows) + " rows" : "") + ")",
                        &why))
    return true;
  const bool couldBand = !plan.banded && !integrator.HasCustomRender() && opts.filmMemoryBytes == 0;
  ctx.Error(desc.film.span, why + "; nothing rendered" + (couldBand ? " (--film-memory renders it in bands)" : ""));
  return false;
}

// Renders into `film`: the integrator's own Render() (bdpt, mlt, sppm) or
// the tile renderer. Returns the sink's error, empty when all went well.
std::string RenderFilm(const Scene &scene, Integrator &integrator, LightGroupFilm &film, const RenderOptions &opts,
                       const FilmPlan &plan, std::atomic<int64_t> *cameraSamples, RenderStats *stats) {
  integrator.Preprocess(scene, *scene.sampler);
  if (integrator.HasCustomRender()) {
    integrator.Render(scene, film, opts);
    return {};
  }
  std::string sinkError;
  if (plan.banded) {
    film.Image().samplesPerPixel = scene.sampler->samplesPerPixel;
    film.Image().seed = opts.seed;
    if (!plan.sink->Begin(film.Image(), film.CroppedPixelBounds().Height(), &sinkError) && sinkError.empty())
      sinkError = "the film's row sink failed";
  }
  if (sinkError.empty()) RenderTiles(scene, integrator, film, opts, plan, cameraSamples, stats, &sinkError);
  return sinkError;
}

// What the render will do, decided before it starts: whether it can and
// may render, and how the film is held.
struct RenderPlan {
  bool canRender = false;  // integrator, sampler and camera, and a valid part
  bool fits = false;       // ... and the film fits in memory
  bool render = false;     // ... and no errors (or --permissive)
  FilmPlan film;
};

// Plans the film (whole or banded, and whether it fits) and sizes its
// window: no rows when nothing will render.
RenderPlan PlanRender(const SceneDescription &desc, const Scene &scene, const Integrator *integrator, bool rangeOk,
                      const RenderOptions &opts, FilmRowSink *sink, LightGroupFilm &film) {
  SceneBuildContext &ctx = *scene.ctx;
  RenderPlan p;
  p.canRender = integrator && scene.sampler && scene.camera && rangeOk;
  if (p.canRender) {
    p.film = PlanFilm(film, *integrator, desc.integrator, opts, sink, ctx);
    p.fits = FilmFits(film, p.film, opts, *integrator, desc, ctx);
  }
  p.render = p.fits && (opts.permissive || CountErrors(desc.diagnostics) + CountErrors(ctx.diagnostics) == 0);
  film.SetWindowRows(!p.render ? 0 : p.film.banded ? p.film.windowRows : film.CroppedPixelBounds().Height());
  return p;
}

// What the render phase measured.
struct RenderRun {
  std::chrono::steady_clock::time_point t0, t1, t2;  // start, render start, render end
  double cpu1 = 0, cpu2 = 0;                         // process CPU seconds at t1, t2
  std::atomic<int64_t> cameraSamples{0};
  std::string sinkError;
  size_t heldBytes = 0;  // the film's storage during the render
};

void FillStats(const SceneDescription &desc, const Scene &scene, const Integrator *integrator,
               const RenderOptions &opts, const RenderPlan &plan, const LightGroupFilm &film, size_t fullBytes,
               const LightGroupImage &img, const RenderRun &run, RenderStats *stats) {
  const SceneBuildContext &ctx = *scene.ctx;
  const int H = film.CroppedPixelBounds().Height();
  stats->buildSeconds = std::chrono::duration<double>(run.t1 - run.t0).count();
  stats->seconds = std::chrono::duration<double>(run.t2 - run.t0).count();
  stats->renderCpuSeconds = run.cpu2 - run.cpu1;
  const double rs = std::chrono::duration<double>(run.t2 - run.t1).count();
  stats->cameraSamples = run.cameraSamples.load();
  stats->samplesPerSecond = rs > 0 ? double(stats->cameraSamples) / rs : 0;
  stats->rays = scene.RayCount();
  stats->peakRSSBytes = PeakRSSBytes();
  stats->filmWidth = img.Width();
  stats->filmHeight = H;
  stats->filmGroups = img.NumGroups();
  stats->filmHalves = img.NumHalves();
  stats->fullFilmBytes = fullBytes;
  stats->filmBytes = run.heldBytes;
  stats->filmBudgetBytes = opts.filmMemoryBytes;
  stats->banded = plan.film.banded && plan.render;
  stats->windowRows = plan.film.banded ? plan.film.windowRows : H;
  stats->sinkError = run.sinkError;
  stats->imageScaleRelativeError = integrator && plan.canRender ? integrator->ImageScaleRelativeError() : 0;
  stats->warnings = stats->errors = 0;
  for (auto &d : ctx.diagnostics) {
    if (d.severity == Diagnostic::Severity::Warning) ++stats->warnings;
    if (d.severity == Diagnostic::Severity::Error) ++stats->errors;
  }
  stats->errors += int(CountErrors(desc.diagnostics));
  stats->rendered = plan.render;
  stats->renderable = plan.fits;
}

}  // namespace

// The steps of a render, as pbrt-v4's RenderCPU: build the scene, create
// the integrator (with its fallback), plan the film, render, report.
LightGroupImage Render(const SceneDescription &desc, const RenderOptions &options, RenderStats *stats,
                       FilmRowSink *sink) {
  RenderRun run;
  run.t0 = std::chrono::steady_clock::now();
  RenderOptions opts = options;  // a part's range is resolved into it below
  // A part keeps both halves: the merged file needs them for the LSC.
  if (opts.sampleRange.active) opts.halves = true;
  std::unique_ptr<tbb::global_control> threads;
  if (opts.nThreads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(opts.nThreads));

  // 1. The scene.
  std::unique_ptr<Scene> scene = BuildScene(desc, SceneBuildOptions(opts));
  SceneBuildContext &ctx = *scene->ctx;

  // 2. The integrator (with its fallback), and the part of the render it splits into.
  std::unique_ptr<Integrator> integrator = CreateIntegrator(desc.integrator, *scene, ctx);
  RenderPart part;
  const bool rangeOk = !opts.sampleRange.active || !integrator ||
                       ResolveSampleRange(*integrator, *scene, &opts, &part, ctx);

  // 3. The film, without rows until the plan says how many it holds.
  LightGroupFilm film(scene->filmParams, *scene->filter,
                      integrator ? integrator->FilmGroups(*scene) : scene->lightGroups, opts.halves ? 2 : 1,
                      /*windowRows=*/0);
  const size_t fullBytes = FullFilmBytes(film);
  const RenderPlan plan = PlanRender(desc, *scene, integrator.get(), rangeOk, opts, sink, film);
  film.Image().part = part;  // a banded part's sink writes a part's file

  // 4. Render.
  run.t1 = std::chrono::steady_clock::now();
  run.cpu1 = ProcessCpuSeconds();
  if (plan.render) {
    run.sinkError = RenderFilm(*scene, *integrator, film, opts, plan.film, &run.cameraSamples, stats);
    if (!run.sinkError.empty()) ctx.Error(SourceSpan{}, "writing the banded film failed: " + run.sinkError);
  } else if (!plan.canRender && rangeOk) {
    ctx.Error(SourceSpan{}, "nothing rendered (missing integrator, sampler or camera)");
  }
  run.t2 = std::chrono::steady_clock::now();
  run.cpu2 = ProcessCpuSeconds();

  // 5. Report.
  run.heldBytes = film.Image().MemoryBytes();
  if (plan.film.banded) film.SetWindowRows(0);  // the rows went to the sink: return only the shape
  if (scene->invalidRays.load() > 0) WarnInvalidRays(*scene, desc, ctx);
  ctx.FlushRepeats();
  LightGroupImage img = film.TakeImage();  // its part came with the film's (EmptyLike keeps it)
  // Integrators that count their own samples (sppm: iterations, mlt:
  // mutations per pixel) record them; the others take the sampler's.
  if (img.samplesPerPixel <= 0) img.samplesPerPixel = scene->sampler ? scene->sampler->samplesPerPixel : 0;
  img.seed = opts.seed;
  if (!rangeOk) img = LightGroupImage();  // nothing to write: the error says why
  if (stats) FillStats(desc, *scene, integrator.get(), opts, plan, film, fullBytes, img, run, stats);
  return img;
}

std::string FilmMemoryReport(const RenderStats &s) {
  std::string r = "film: " + FilmShape(s.filmGroups, s.filmHalves, s.filmWidth, s.filmHeight) + " = " +
                  MiB(s.fullFilmBytes);
  if (s.banded)
    r += "; banded: a window of " + std::to_string(s.windowRows) + " rows (" + MiB(s.filmBytes) + ") streamed to disk in " +
         std::to_string(s.bandFlushes) + " bands";
  else
    r += ", whole in memory";
  r += s.filmBudgetBytes > 0 ? " (budget " + MiB(s.filmBudgetBytes) + ")" : " (no budget)";
  if (s.tileBufferBytes > 0) r += "; tiles in flight " + MiB(s.tileBufferBytes);
  return r + "; peak RSS " + MiB(s.peakRSSBytes);
}

}  // namespace lsc
