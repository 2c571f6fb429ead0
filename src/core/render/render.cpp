#include "render/render.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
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

namespace lsc {

size_t PeakRSSBytes() {
  std::ifstream f("/proc/self/status");
  std::string line;
  while (std::getline(f, line))
    if (line.rfind("VmHWM:", 0) == 0) return size_t(std::strtoull(line.c_str() + 6, nullptr, 10)) * 1024;
  return 0;
}

namespace {

// pbrt-v3-like progress bar on stderr: [+++++    ] (elapsed|eta).
class ProgressBar {
 public:
  ProgressBar(int64_t total, const std::string &title, bool quiet) : total_(total), title_(title), quiet_(quiet) {
    start_ = std::chrono::steady_clock::now();
    if (!quiet_) thread_ = std::thread([this] { Run(); });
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
    std::fprintf(stderr, "\r%s: [%s] %lld/%lld (%.1fs|%.1fs)  ", title_.c_str(), bar.c_str(), (long long)d,
                 (long long)total_, elapsed, final ? 0.0 : eta);
    std::fflush(stderr);
  }
  int64_t total_;
  std::string title_;
  bool quiet_;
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

void RenderTiles(const Scene &scene, const Integrator &integrator, LightGroupFilm &film, const RenderOptions &opts,
                 std::atomic<int64_t> *cameraSamples) {
  const int tileSize = 16;
  Bounds2i sb = film.SampleBounds();
  int ntx = (sb.Width() + tileSize - 1) / tileSize, nty = (sb.Height() + tileSize - 1) / tileSize;
  if (ntx <= 0 || nty <= 0 || !scene.sampler) return;
  // Phase period: tiles c apart never share pixels through the filter.
  Vec2f r = scene.filter->radius;
  int c = 1 + int(std::ceil((2 * std::max(r.x, r.y) + 2) / float(tileSize)));
  std::vector<std::vector<TileJob>> phases(size_t(c * c));
  for (int ty = 0; ty < nty; ++ty)
    for (int tx = 0; tx < ntx; ++tx) {
      TileJob j;
      j.bounds.pMin = {sb.pMin.x + tx * tileSize, sb.pMin.y + ty * tileSize};
      j.bounds.pMax = {std::min(j.bounds.pMin.x + tileSize, sb.pMax.x), std::min(j.bounds.pMin.y + tileSize, sb.pMax.y)};
      j.index = ty * ntx + tx;
      phases[size_t((tx % c) + c * (ty % c))].push_back(j);
    }
  ProgressBar progress(int64_t(ntx) * nty, "Rendering", opts.quiet);
  const Sampler &proto = *scene.sampler;
  const float rayDiffScale = std::max(.125f, 1 / std::sqrt(float(proto.samplesPerPixel)));
  const bool halves = film.NumHalves() > 1;
  for (auto &phase : phases) {
    tbb::parallel_for(size_t(0), phase.size(), [&](size_t k) {
      const TileJob &job = phase[k];
      MemoryArena arena;
      GroupRadiance L;
      L.entries.reserve(16);
      LightGroupFilm::Tile tile;
      film.InitTile(job.bounds, &tile);
      std::unique_ptr<Sampler> sampler = proto.Clone(uint64_t(job.index) + 1);
      int64_t n = 0;
      for (int y = job.bounds.pMin.y; y < job.bounds.pMax.y; ++y)
        for (int x = job.bounds.pMin.x; x < job.bounds.pMax.x; ++x) {
          Point2i pixel{x, y};
          sampler->StartPixel(pixel);
          do {
            CameraSample cs;
            Vec2f j = sampler->Get2D();
            cs.pFilm = Vec2f(float(x) + j.x, float(y) + j.y);
            cs.time = sampler->Get1D();
            cs.pLens = sampler->Get2D();
            RayDifferential ray;
            float w = scene.camera->GenerateRayDifferential(cs, &ray);
            ray.medium = scene.cameraMedium;
            ray.ScaleDifferentials(rayDiffScale);
            L.Clear();
            if (w > 0) {
              integrator.Li(ray, scene, *sampler, arena, &L);
              if (w != 1) L.Scale(w);
              Spectrum total = L.Total();
              float y = total.Luminance();
              if (total.HasNaN() || y < -1e-5f || std::isinf(y)) L.Clear();  // pbrt-v3 drops such samples
            }
            const int half = SampleHalf(sampler->CurrentSampleNumber(), sampler->samplesPerPixel, halves ? 2 : 1);
            tile.AddSample(cs.pFilm, L, half);
            arena.Reset();
            ++n;
          } while (sampler->StartNextSample());
        }
      film.MergeTile(tile);  // tiles of one phase are disjoint: no lock needed
      cameraSamples->fetch_add(n, std::memory_order_relaxed);
      progress.Update();
    });
  }
  progress.Done();
}

}  // namespace

LightGroupImage Render(const SceneDescription &desc, const RenderOptions &opts, RenderStats *stats) {
  auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<tbb::global_control> threads;
  if (opts.nThreads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, size_t(opts.nThreads));

  BuildOptions bo;
  bo.quiet = opts.quiet;
  bo.quick = opts.quick;
  bo.lightScale = opts.lightScale;
  bo.sppOverride = opts.sppOverride > 0 ? opts.sppOverride : (opts.quick ? 1 : -1);
  bo.seed = opts.seed;
  bo.haveCrop = opts.haveCrop;
  for (int i = 0; i < 4; ++i) bo.crop[i] = opts.crop[i];
  std::unique_ptr<Scene> scene = BuildScene(desc, bo);
  SceneBuildContext &ctx = *scene->ctx;

  // Integrator by name; the ones lsc lacks fall back to path.
  const Entity &ie = desc.integrator;
  std::string type = ie.type.empty() ? "path" : ie.type;
  const IntegratorFactory *f = IntegratorRegistry::Instance().Find(type);
  ParamSet empty;
  const ParamSet *iparams = &ie.params;
  if (!f) {
    ctx.Warning(ie.span, "integrator \"" + type + "\" is not supported yet; using \"path\" with its maxdepth");
    f = IntegratorRegistry::Instance().Find("path");
    // Keep maxdepth (all of these integrators have it), report the rest as unused.
    iparams = &ie.params;
  }
  std::unique_ptr<Integrator> integrator;
  if (f) {
    TextureParams tp(*iparams, ctx, ie.span);
    integrator = (*f)(tp, *scene);
  }
  if (IntegratorRegistry::Instance().Find(type)) WarnUnusedParameters(ie.params, ctx);
  else ie.params.MarkAllUsed();
  (void)empty;

  LightGroupFilm film(scene->filmParams, *scene->filter,
                      integrator ? integrator->FilmGroups(*scene) : scene->lightGroups, opts.halves ? 2 : 1);
  auto t1 = std::chrono::steady_clock::now();
  std::atomic<int64_t> cameraSamples{0};
  if (integrator && scene->sampler && scene->camera) {
    integrator->Preprocess(*scene, *scene->sampler);
    if (integrator->HasCustomRender()) integrator->Render(*scene, film, opts);
    else RenderTiles(*scene, *integrator, film, opts, &cameraSamples);
  } else {
    ctx.Error(SourceSpan{}, "nothing rendered (missing integrator, sampler or camera)");
  }
  auto t2 = std::chrono::steady_clock::now();

  LightGroupImage img = film.TakeImage();
  // Integrators that count their own samples (sppm: iterations, mlt:
  // mutations per pixel) record them; the others take the sampler's.
  if (img.samplesPerPixel <= 0) img.samplesPerPixel = scene->sampler ? scene->sampler->samplesPerPixel : 0;
  img.seed = opts.seed;
  if (stats) {
    stats->buildSeconds = std::chrono::duration<double>(t1 - t0).count();
    stats->seconds = std::chrono::duration<double>(t2 - t0).count();
    double rs = std::chrono::duration<double>(t2 - t1).count();
    stats->cameraSamples = cameraSamples.load();
    stats->samplesPerSecond = rs > 0 ? double(stats->cameraSamples) / rs : 0;
    stats->rays = scene->RayCount();
    stats->peakRSSBytes = PeakRSSBytes();
    stats->warnings = stats->errors = 0;
    for (auto &d : ctx.diagnostics) {
      if (d.severity == Diagnostic::Severity::Warning) ++stats->warnings;
      if (d.severity == Diagnostic::Severity::Error) ++stats->errors;
    }
  }
  return img;
}

}  // namespace lsc
