// Light selection strategies on the bundled many-light scenes: efficiency of
// "bvh" (integrator/light_bvh.h) against pbrt-v3's "spatial" and "power"
// (and "uniform" on request), path tracing at the scene's own maxdepth.
//
//   bench_light_sampler [--scenes fish100,...] [--res-scale 0.2] [--spp 16] [--seeds 2] [--gt-time 15]
//
// Error: relMSE of the beauty (bench_common.h RelMse, refs/README.md's
// formula) against a long render by the "power" strategy (a pbrt-v3
// strategy, so a bias of the BVH cannot hide in its own reference), with
// the reference's own noise subtracted: the reference keeps its two sample
// halves A and B, its per-pixel variance is (A - B)^2 / 4, and
//   relMSE = mean over pixels and channels of ((x - r)^2 - (A - B)^2 / 4) / (r^2 + 1e-2).
// Time: the render phase's CPU seconds (scene build excluded; the light
// sampler's own set-up, e.g. the spatial strategy's voxel tables or the
// BVH build, included). Efficiency = 1 / (relMSE x CPU s): for an unbiased
// estimator relMSE falls as 1 / spp while time grows with spp, so the
// product does not depend on the spp a row was measured at (the fixed
// set-up aside), and the ratio of two strategies' efficiencies is the
// ratio of the times they need for equal error. Small test renders make a
// strategy's set-up (the spatial voxel tables above all) a large part of the
// time, so a second efficiency leaves it out: a 1-spp pilot per render gives
// the fixed part a of cost(n) = a + c n, and "per-sample efficiency" is
// 1 / (relMSE x c n), what a long render approaches. The equal-time relMSE
// column is each strategy's relMSE scaled to the CPU time of the spatial row.
// Every configuration renders --seeds times; the table gives the mean
// relMSE and time and, in brackets, the efficiency range over the seeds.
//
// Dead ends: the BVH walk ends without a light where both children of a
// node have zero importance although the node had some (its bounds are
// looser). The "bvh dead ends" line gives LightBVH::NoLightProbability
// averaged over the first surface hits of a 64 x 48 grid of camera rays
// (with each hit's normal and horizon, as next-event estimation uses them;
// and without the horizon, to tell which test leaves them).
#include "bench_common.h"
#include "integrator/light_bvh.h"
#include "scene/scene_builder.h"

using namespace lsc;
using namespace lsc::bench;

namespace {

struct SceneRef {
  std::string name, file;
};

const std::vector<SceneRef> kScenes = {
    {"luxballs33", "scenes/luxballs33/luxballs33.pbrt"}, {"dragon50", "scenes/dragon50/dragon50.pbrt"},
    {"fish100", "scenes/fish100/fish100.pbrt"},          {"balls_extra", "scenes/balls/balls_extra.pbrt"},
    {"dragon_extra", "scenes/dragon/dragon_extra.pbrt"}, {"corridor_extra", "scenes/corridor/corridor_extra.pbrt"},
    {"cherry_extra", "scenes/cherry/cherry_extra.pbrt"}, {"watch_extra", "scenes/watch/watch_extra.pbrt"},
};

// relMSE of x against the reference's mean r, less the reference's own
// variance estimated from its halves a and b.
double RelMseCorrected(const std::vector<float> &x, const std::vector<float> &r, const std::vector<float> &a,
                       const std::vector<float> &b, double *refNoise) {
  double s = 0, noise = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    double d = double(x[i]) - double(r[i]), h = double(a[i]) - double(b[i]);
    double den = double(r[i]) * double(r[i]) + 1e-2;
    s += d * d / den;
    noise += h * h / 4 / den;
  }
  *refNoise = noise / double(x.size());
  return (s - noise) / double(x.size());
}

// Mean probability that the BVH walk chooses no light at the camera rays'
// first hits, and the share of hits where it is over 10 %.
void DeadEnds(const SceneDescription &desc, double *mean, double *over10, double *meanNoHorizon) {
  BuildOptions bo;
  bo.quiet = true;
  std::unique_ptr<Scene> scene = BuildScene(desc, bo);
  LightBVH bvh(scene->lights);
  MemoryArena arena;
  const int nx = 64, ny = 48;
  const float w = float(scene->filmParams.xResolution), h = float(scene->filmParams.yResolution);
  double sum = 0, big = 0, sumNoHorizon = 0;
  int hits = 0;
  for (int y = 0; y < ny; ++y)
    for (int x = 0; x < nx; ++x) {
      CameraSample cs;
      cs.pFilm = Vec2f((float(x) + 0.5f) * w / nx, (float(y) + 0.5f) * h / ny);
      cs.pLens = Vec2f(0.5f, 0.5f);
      RayDifferential ray;
      if (scene->camera->GenerateRayDifferential(cs, &ray) == 0) continue;
      SurfaceInteraction isect;
      if (!scene->Intersect(ray, &isect)) continue;
      ComputeScatteringFunctions(&isect, ray, arena, true);
      if (!isect.bsdf) continue;
      double p = bvh.NoLightProbability(isect.p, isect.shading.n, LightHorizon(isect));
      sum += p;
      big += p > 0.1;
      sumNoHorizon += bvh.NoLightProbability(isect.p, isect.shading.n);
      ++hits;
      arena.Reset();
    }
  *mean = hits ? sum / hits : 0;
  *over10 = hits ? big / hits : 0;
  *meanNoHorizon = hits ? sumNoHorizon / hits : 0;
}

struct Row {
  std::string strategy;
  double relMse = 0, cpu = 0, fixed = 0, effMin = INFINITY, effMax = 0;
  int spp = 0;
  double Efficiency() const { return relMse > 0 && cpu > 0 ? 1 / (relMse * cpu) : 0; }
  double SampleEfficiency() const { return relMse > 0 && cpu > fixed ? 1 / (relMse * (cpu - fixed)) : 0; }
};

}  // namespace

int main(int argc, char **argv) {
  Flags flags("bench_light_sampler", "Efficiency (1 / (relMSE x CPU s)) of the light selection strategies on the "
                                     "bundled many-light scenes");
  std::string names;
  for (const auto &s : kScenes) {
    if (!names.empty()) names += ",";
    names += s.name;
  }
  flags.Declare("scenes", names, "scenes, comma separated");
  flags.Declare("strategies", "bvh,spatial,power", "lightsamplestrategy values, comma separated");
  flags.Declare("res-scale", "0.2", "film resolution scale (the scenes are 400x300)");
  flags.Declare("spp", "16", "samples per pixel of the compared renders");
  flags.Declare("seeds", "2", "renders per strategy and scene (seeds 1..N)");
  flags.Declare("gt-time", "15", "reference render time, seconds at --nthreads (power strategy, cached)");
  flags.Declare("nthreads", "2", "render threads");
  int code = 0;
  if (!flags.Parse(argc, argv, &code)) return code;
  const int threads = flags.Int("nthreads"), spp = flags.Int("spp"), seeds = std::max(1, flags.Int("seeds"));
  const double scale = flags.Num("res-scale"), gtBudget = flags.Num("gt-time") * threads;
  std::printf("%s\n", MachineLine().c_str());
  std::printf(
      "path tracing, scene maxdepth, res-scale %g, %d spp, %d seed(s), %d threads; reference: power, %g CPU s\n\n",
      scale, spp, seeds, threads, gtBudget);
  std::printf("| scene | px | strategy | spp | render CPU s (fixed) | relMSE | efficiency (range) | vs spatial | "
              "equal-time relMSE | per-sample efficiency | vs spatial |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::fflush(stdout);
  for (const std::string &name : flags.List("scenes")) {
    auto it = std::find_if(kScenes.begin(), kScenes.end(), [&](const SceneRef &s) { return s.name == name; });
    if (it == kScenes.end()) {
      std::fprintf(stderr, "unknown scene %s\n", name.c_str());
      return 2;
    }
    std::unique_ptr<SceneDescription> desc = LoadScene(RepoRoot() / it->file);
    ScaleResolution(desc.get(), scale);
    double gtCpu = 0;
    bool cached = false;
    LightGroupImage gt = SceneGroundTruth(*desc, name, scale, gtBudget, threads, 12345, &gtCpu, &cached);
    std::vector<float> r = gt.Combine(), ra = gt.Combine({}, 0), rb = gt.Combine({}, 1);
    std::vector<Row> rows;
    double refNoise = 0;
    for (const std::string &strategy : flags.List("strategies")) {
      SceneDescription d = *desc;
      SetIntegrator(&d, "path", strategy);
      Row row;
      row.strategy = strategy;
      for (int s = 1; s <= seeds; ++s) {
        TimedRender pilot = RenderScene(d, 1, uint64_t(s) ^ 0x9e3779b97f4a7c15ull, threads);
        TimedRender tr = RenderScene(d, spp, uint64_t(s), threads);
        double c = spp > 1 ? std::max(0.0, (tr.renderCpu - pilot.renderCpu) / (spp - 1)) : tr.renderCpu;
        row.fixed += std::clamp(pilot.renderCpu - c, 0.0, tr.renderCpu) / seeds;
        double rel = RelMseCorrected(tr.image.Combine(), r, ra, rb, &refNoise);
        row.relMse += rel / seeds;
        row.cpu += tr.renderCpu / seeds;
        row.spp = tr.spp;
        double eff = rel > 0 ? 1 / (rel * tr.renderCpu) : INFINITY;
        row.effMin = std::min(row.effMin, eff);
        row.effMax = std::max(row.effMax, eff);
      }
      rows.push_back(row);
    }
    const Row *spatial = nullptr;
    for (const Row &row : rows)
      if (row.strategy == "spatial") spatial = &row;
    for (const Row &row : rows) {
      double ratio = spatial && spatial->Efficiency() > 0 ? row.Efficiency() / spatial->Efficiency() : 0;
      double ratioS = spatial && spatial->SampleEfficiency() > 0 ? row.SampleEfficiency() / spatial->SampleEfficiency()
                                                                 : 0;
      double eqTime = spatial ? row.relMse * row.cpu / spatial->cpu : row.relMse;
      std::printf("| %s | %dx%d | %s | %d | %.2f (%.2f) | %.4g | %.3g (%.3g-%.3g) | %s | %.4g | %.3g | %s |\n",
                  name.c_str(), gt.Width(), gt.Height(), row.strategy.c_str(), row.spp, row.cpu, row.fixed, row.relMse,
                  row.Efficiency(), row.effMin, row.effMax, spatial ? Fmt("%.2fx", ratio).c_str() : "-", eqTime,
                  row.SampleEfficiency(), spatial ? Fmt("%.2fx", ratioS).c_str() : "-");
    }
    std::printf("|  | reference | power | | %s | noise %.3g | | | | | |\n",
                cached ? "cached" : Fmt("%.0f", gtCpu).c_str(), refNoise);
    double deadMean = 0, deadOver = 0, deadNoHorizon = 0;
    DeadEnds(*desc, &deadMean, &deadOver, &deadNoHorizon);
    std::printf("|  | bvh dead ends | mean %.1f %% of the choices (%.1f %% without the horizon test) | | over 10 %% "
                "at %.1f %% of the hits | | | | | | |\n",
                100 * deadMean, 100 * deadNoHorizon, 100 * deadOver);
    std::fflush(stdout);
  }
  std::printf("\nload at the end: %s\n", LoadAverage().c_str());
  return 0;
}
