// Embree's raw ray rate on a scene's geometry beside lsc-pbrt's path tracer
// rate on the same scene (issue 12: the path tracer should reach at least
// half of the raw rate).
//
//   bench_embree_raw [--rays 2000000] [--nthreads 2] [--spp 0] [--repeat 3] [--scenes a.pbrt,b.pbrt]
//   (default scenes: ../shared/refs cornell-box and the bundled luxballs33)
//
// The scene is read by our parser and built by our scene builder (the same
// Embree BVH the renderer traces, user geometry and instances included).
// Three sets of `--rays` incoherent rays are made before timing:
//   random    origins uniform in the scene bounds, directions uniform on the sphere;
//   camera    the camera's rays at random film positions, each turned to a
//             uniformly random direction from the camera (scattered);
//   bounce    from the first hit of each camera ray (offset along the
//             normal), a uniform direction: what a path's second segment traces.
// Each set goes through rtcIntersect1 (closest hit) and rtcOccluded1 (any hit;
// the shadow ray runs between the bounce origin and a random point in the
// bounds, as a ray to a light would), split over --nthreads threads; the best
// of --repeat passes is printed as rays/s. Then lsc::Render renders the scene
// (its own settings, --spp > 0 overrides) at --nthreads and prints the path
// tracer's rays/s (every Scene::Intersect / IntersectP call, over the
// render phase), and its ratio to the raw rates.
#include <embree3/rtcore.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "bench_common.h"
#include "parser/parser.h"
#include "render/render.h"
#include "sampler/rng.h"
#include "scene/scene.h"
#include "scene/scene_builder.h"

namespace {

using namespace lsc;

Vec3f UniformSphere(RNG &rng) {
  float z = 1 - 2 * rng.UniformFloat();
  float r = std::sqrt(std::max(0.f, 1 - z * z));
  float phi = 2 * float(M_PI) * rng.UniformFloat();
  return Vec3f(r * std::cos(phi), r * std::sin(phi), z);
}

RTCRay MakeRay(const Vec3f &o, const Vec3f &d, float tfar) {
  RTCRay r;
  r.org_x = o.x, r.org_y = o.y, r.org_z = o.z;
  r.dir_x = d.x, r.dir_y = d.y, r.dir_z = d.z;
  r.tnear = 0, r.tfar = tfar, r.time = 0, r.mask = 0xffffffffu, r.id = 0, r.flags = 0;
  return r;
}

Vec3f InBounds(const Bounds3f &b, RNG &rng) {
  Vec3f d = b.Diagonal();
  return Vec3f(b.pMin.x + d.x * rng.UniformFloat(), b.pMin.y + d.y * rng.UniformFloat(),
               b.pMin.z + d.z * rng.UniformFloat());
}

struct Rate {
  double wall = 0, cpu = 0;  // rays per wall second, per CPU second (all threads)
};

// Runs `fn(begin, end)` over [0, n) on `threads` threads; returns the wall
// seconds and adds the process CPU seconds it took to *cpu.
template <typename F>
double Parallel(size_t n, int threads, F fn, double *cpu) {
  const double c0 = ProcessCpuSeconds();
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] { fn(n * size_t(t) / size_t(threads), n * size_t(t + 1) / size_t(threads)); });
  for (auto &th : pool) th.join();
  *cpu = ProcessCpuSeconds() - c0;
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Best of `repeat` passes of `trace` (true: the ray hit) over every ray,
// wall and CPU time, and the share of rays that hit.
template <typename TraceOne>
Rate RayRate(const std::vector<RTCRay> &rays, int threads, int repeat, double *hitFraction, TraceOne trace) {
  double best = 1e30, bestCpu = 1e30, cpu = 0;
  std::vector<char> hit(rays.size());
  for (int k = 0; k < repeat; ++k) {
    double s = Parallel(
        rays.size(), threads,
        [&](size_t b, size_t e) {
          RTCIntersectContext ctx;
          rtcInitIntersectContext(&ctx);
          for (size_t i = b; i < e; ++i) hit[i] = trace(&ctx, rays[i]);
        },
        &cpu);
    best = std::min(best, s);
    bestCpu = std::min(bestCpu, cpu);
  }
  size_t h = 0;
  for (char c : hit) h += size_t(c);
  *hitFraction = rays.empty() ? 0 : double(h) / double(rays.size());
  return Rate{double(rays.size()) / best, double(rays.size()) / std::max(1e-9, bestCpu)};
}

Rate IntersectRate(RTCScene scene, const std::vector<RTCRay> &rays, int threads, int repeat, double *hitFraction) {
  return RayRate(rays, threads, repeat, hitFraction, [scene](RTCIntersectContext *ctx, const RTCRay &ray) {
    RTCRayHit rh;
    rh.ray = ray;
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene, ctx, &rh);
    return rh.hit.geomID != RTC_INVALID_GEOMETRY_ID;
  });
}

Rate OccludedRate(RTCScene scene, const std::vector<RTCRay> &rays, int threads, int repeat, double *hitFraction) {
  return RayRate(rays, threads, repeat, hitFraction, [scene](RTCIntersectContext *ctx, const RTCRay &ray) {
    RTCRay r = ray;
    rtcOccluded1(scene, ctx, &r);
    return r.tfar < 0;
  });
}

int RunScene(const std::string &file, size_t nRays, int threads, int spp, int repeat) {
  std::unique_ptr<SceneDescription> desc = ParseFiles({file});
  BuildOptions bo;
  bo.quiet = true;
  std::unique_ptr<Scene> scene = BuildScene(*desc, bo);
  if (!scene->root || !scene->camera) {
    std::fprintf(stderr, "bench_embree_raw: %s: no geometry or no camera\n", file.c_str());
    return 1;
  }
  const Bounds3f b = scene->bounds;
  const float diag = Length(b.Diagonal());
  const FilmParams &fp = scene->filmParams;
  const float xres = float(fp.xResolution), yres = float(fp.yResolution);
  RNG rng(7);
  std::vector<RTCRay> random, camera, bounce, shadow;
  random.reserve(nRays), camera.reserve(nRays), bounce.reserve(nRays), shadow.reserve(nRays);
  for (size_t i = 0; i < nRays; ++i) random.push_back(MakeRay(InBounds(b, rng), UniformSphere(rng), INFINITY));
  // Camera rays at random film positions, turned to random directions; and
  // the bounce rays from the first hits of the unturned camera rays.
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  size_t tries = 0;
  while (bounce.size() < nRays && tries < 20 * nRays) {
    ++tries;
    CameraSample cs;
    cs.pFilm = Vec2f(rng.UniformFloat() * xres, rng.UniformFloat() * yres);
    cs.pLens = Vec2f(rng.UniformFloat(), rng.UniformFloat());
    RayDifferential ray;
    if (scene->camera->GenerateRayDifferential(cs, &ray) <= 0) continue;
    if (camera.size() < nRays) camera.push_back(MakeRay(ray.o, UniformSphere(rng), INFINITY));
    RTCRayHit rh;
    rh.ray = MakeRay(ray.o, ray.d, ray.tMax);
    rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
    rtcIntersect1(scene->root, &ctx, &rh);
    if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) continue;
    Vec3f p = ray.o + ray.d * rh.ray.tfar;
    Vec3f n = Normalize(Vec3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z));
    if (Dot(n, ray.d) > 0) n = -n;
    Vec3f o = p + n * (1e-4f * diag);
    Vec3f d = UniformSphere(rng);
    if (Dot(d, n) < 0) d = -d;
    bounce.push_back(MakeRay(o, d, INFINITY));
    Vec3f to = InBounds(b, rng) - o;
    shadow.push_back(MakeRay(o, to, 0.999f));
  }
  std::printf("\n%s: bounds diagonal %.3g, %zu rays per set, %d threads, best of %d\n", file.c_str(), diag, nRays,
              threads, repeat);
  if (bounce.size() < nRays)
    std::printf("  (camera rays hit little: %zu bounce rays from %zu camera rays)\n", bounce.size(), tries);
  std::printf("  %-8s %20s %20s %6s %20s %20s %6s\n", "rays", "rtcIntersect1/wall s", "rtcIntersect1/CPU s", "hit",
              "rtcOccluded1/wall s", "rtcOccluded1/CPU s", "hit");
  double hf = 0, of = 0;
  double best = 0, worst = 1e30;  // per CPU second
  Rate bounceRate;
  struct Set {
    const char *name;
    const std::vector<RTCRay> *isect, *occl;
  } sets[] = {{"random", &random, &random}, {"camera", &camera, &camera}, {"bounce", &bounce, &shadow}};
  for (const Set &s : sets) {
    Rate ir = IntersectRate(scene->root, *s.isect, threads, repeat, &hf);
    Rate orate = OccludedRate(scene->root, *s.occl, threads, repeat, &of);
    std::printf("  %-8s %18.2f M %18.2f M %5.0f%% %18.2f M %18.2f M %5.0f%%%s\n", s.name, ir.wall * 1e-6, ir.cpu * 1e-6,
                100 * hf, orate.wall * 1e-6, orate.cpu * 1e-6, 100 * of,
                s.isect == s.occl ? "" : "  (occluded: bounce origin to a random point in the bounds)");
    if (s.isect == &bounce) bounceRate = ir;
    best = std::max(best, ir.cpu);
    worst = std::min(worst, ir.cpu);
  }
  scene.reset();
  RenderOptions opts;
  opts.nThreads = threads;
  opts.quiet = true;
  if (spp > 0) opts.sppOverride = spp;
  RenderStats st;
  LightGroupImage img = Render(*desc, opts, &st);
  const double renderSeconds = st.seconds - st.buildSeconds;
  const double pathRate = renderSeconds > 0 ? double(st.rays) / renderSeconds : 0;
  const double pathCpuRate = st.renderCpuSeconds > 0 ? double(st.rays) / st.renderCpuSeconds : 0;
  std::printf("  lsc-pbrt %s: %dx%d, %lld spp, %.2f s render (%.2f s CPU), %lld rays: %.2f M rays/wall s, %.2f M "
              "rays/CPU s\n    = %.0f%% of the bounce set's rtcIntersect1 rate per CPU s (%.0f%%-%.0f%% of the three "
              "sets'; per wall s %.0f%% of the bounce set's)\n",
              desc->integrator.type.empty() ? "path" : desc->integrator.type.c_str(), img.Width(), img.Height(),
              (long long)img.samplesPerPixel, renderSeconds, st.renderCpuSeconds, (long long)st.rays, pathRate * 1e-6,
              pathCpuRate * 1e-6, 100 * pathCpuRate / std::max(1e-9, bounceRate.cpu),
              100 * pathCpuRate / std::max(1e-9, best), 100 * pathCpuRate / std::max(1e-9, worst),
              100 * pathRate / std::max(1e-9, bounceRate.wall));
  return 0;
}

}  // namespace

int main(int argc, char **argv) {
  bench::Flags flags("bench_embree_raw", "Embree's raw rtcIntersect1/rtcOccluded1 rate beside the path tracer's");
  flags.Declare("rays", "2000000", "rays per set");
  flags.Declare("nthreads", "2", "threads");
  flags.Declare("spp", "0", "> 0: the render's samples per pixel (default: the scene's)");
  flags.Declare("repeat", "3", "timed passes per set (the best is printed)");
  flags.Declare("scenes", "", "comma-separated scene files (default: the refs cornell box and luxballs33)");
  int exitCode = 0;
  if (!flags.Parse(argc, argv, &exitCode)) return exitCode;
  std::vector<std::string> scenes = flags.List("scenes");
  if (scenes.empty()) {
    const std::string shared = LSC_SHARED_DIR;
    const std::string cb = shared + "/refs/scenes/cornell-box/scene.pbrt";
    if (!shared.empty() && std::filesystem::exists(cb)) scenes.push_back(cb);
    else
      std::printf(
          "bench_embree_raw: %s absent (configure with -DLSC_SHARED_DIR=...): the refs cornell box is skipped\n",
          cb.c_str());
    scenes.push_back(std::string(LSC_SOURCE_DIR) + "/scenes/luxballs33/luxballs33.pbrt");
  }
  std::printf("%s\n", bench::MachineLine().c_str());
  int rc = 0;
  for (const std::string &s : scenes) {
    try {
      rc |= RunScene(s, size_t(std::max(1, flags.Int("rays"))), std::max(1, flags.Int("nthreads")), flags.Int("spp"),
                     std::max(1, flags.Int("repeat")));
    } catch (const std::exception &e) {
      std::fprintf(stderr, "bench_embree_raw: %s: %s\n", s.c_str(), e.what());
      rc = 1;
    }
  }
  return rc;
}
