// bench/lsc_thesis: the thesis's LSC experiments (its Figures 18-20) on our
// luxballs33, dragon50 and fish100.
//
// Per scene the light-group buffers are rendered ONCE (two half-sample sets,
// the scene's own integrator; by default 256 spp at 200x150, because at the
// scenes' own 32 spp the two halves differ by more than the LSC's bounds) and
// written as a light-group EXR;
// every optimizer run then works on those buffers, exactly what
//   lsc-pbrt --lsc --lsc-buffers <scene>.exr --lsc-optimizer ga
//            --lsc-ga-generations N --lsc-ga-population 15 --lsc-ga-seed S
//            --lsc-verify off scenes/<scene>/<scene>.pbrt
// does, through the library (LightSourceCleaner::Run, no scene written).
// The GA runs in float mode ("include light-group scales") with 15
// chromosomes for 100, 500 and 1000 generations, each for several seeds
// (median and range of lights kept); "sparse" runs once (deterministic).
//
//   bench_lsc_thesis [--seeds 1,2,3 --generations 100,500,1000 --res-scale 1]
#include "bench_common.h"
#include "lsc/light_source_cleaner.h"

using namespace lsc;
using namespace lsc::bench;

namespace {

struct ThesisFigure {
  const char *scene;
  int before, g100, g500, g1000;
};
constexpr ThesisFigure kThesis[] = {{"luxballs33", 33, 29, 11, 12}, {"dragon50", 50, 41, 26, 24}, {"fish100", 100, 95, 70, 58}};

int ThesisLights(const std::string &scene, int gens) {
  for (const ThesisFigure &f : kThesis)
    if (scene == f.scene) return gens == 100 ? f.g100 : gens == 500 ? f.g500 : gens == 1000 ? f.g1000 : -1;
  return -1;
}

struct Run {
  int lights = 0;
  bool within = false;
  MetricValues m, merged;
  double seconds = 0;
};

double Median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Row {
  std::string scene, optimizer;
  int gens = 0, before = 0, thesis = -1;
  std::vector<Run> runs;
};

}  // namespace

int main(int argc, char **argv) {
  Flags flags("bench_lsc_thesis", "The thesis's LSC experiments: ga (float, 15 chromosomes) and sparse on luxballs33, "
                                  "dragon50, fish100.");
  flags.Declare("scenes", "luxballs33,dragon50,fish100", "scenes (scenes/<name>/<name>.pbrt)");
  flags.Declare("generations", "100,500,1000", "GA generation counts");
  flags.Declare("seeds", "1,2,3", "GA seeds (median and range over them)");
  flags.Declare("population", "15", "GA chromosomes");
  flags.Declare("spp", "256", "buffer samples per pixel (-1: the scene's sampler, 32)");
  flags.Declare("res-scale", "0.5", "film resolution scale (the scenes are 400x300)");
  flags.Declare("nthreads", "2", "threads");
  flags.Declare("seed", "1", "buffer render seed");
  flags.Declare("out", (RepoRoot() / "bench/results/lsc_thesis").string(), "output folder");
  int code = 0;
  if (!flags.Parse(argc, argv, &code)) return code;
  try {
    const int threads = flags.Int("nthreads");
    fs::path out = flags.Str("out");
    fs::create_directories(out);
    const double t0 = WallSeconds();
    std::printf("bench_lsc_thesis: %s\n", MachineLine().c_str());
    std::printf("ga: float mode, %d chromosomes, seeds %s; bounds: lsc defaults (mean dE <= 1, p99 dE <= 2.3, "
                "relL1 <= 0.02) for sparse, the GA's own threshold (simple difference < 0.01) for ga\n\n",
                flags.Int("population"), flags.Str("seeds").c_str());
    std::vector<Row> rows;
    Csv csv(out / "lsc_thesis.csv");
    csv.Row({"scene", "optimizer", "generations", "seed", "lights_before", "lights_after", "thesis_lights",
             "within_bounds", "mean_dE", "p99_dE", "relL1", "simple_difference", "merged_mean_dE", "seconds"});

    for (const std::string &name : flags.List("scenes")) {
      fs::path file = RepoRoot() / "scenes" / name / (name + ".pbrt");
      auto scene = LoadScene(file);
      ScaleResolution(scene.get(), flags.Num("res-scale"));
      int spp = flags.Int("spp");
      if (spp <= 0) spp = IntParam(scene->sampler.params, "pixelsamples", 16);
      TimedRender buf = RenderScene(*scene, spp, uint64_t(flags.Int("seed")), threads, /*halves=*/true);
      fs::path exr = out / (name + ".exr");
      std::string err;
      if (!WriteLightGroupExr(exr.string(), buf.image, &err)) std::printf("warning: %s\n", err.c_str());
      // Read back, as --lsc-buffers would: the runs below use the file's buffers.
      LightGroupImage buffers;
      if (!ReadLightGroupExr(exr.string(), &buffers, &err)) throw std::runtime_error(err);
      CheckBuffersMatchScene(*scene, buffers);
      const int before = int(scene->lights.size());
      std::printf("%s: %d lights, buffers %dx%d %d spp (2 halves) in %.1f s wall / %.1f CPU s -> %s\n", name.c_str(),
                  before, buffers.Width(), buffers.Height(), spp, buf.wall, buf.cpu, exr.c_str());
      buf.image = LightGroupImage();
      std::fflush(stdout);

      auto runOnce = [&](const std::string &opt, int gens, uint64_t gaSeed) {
        LscOptions o;
        o.optimizer = opt;
        o.writeScene = false;
        o.verify = false;
        o.writeReport = false;
        o.ga.mode = GeneticOptions::Mode::Float;
        o.ga.populationSize = flags.Int("population");
        o.ga.generations = gens;
        o.ga.seed = gaSeed;
        double w0 = WallSeconds();
        LscResult r = LightSourceCleaner(o).Run(*scene, buffers);
        // Say what the LSC said (e.g. "spp too low for the bounds"), once per scene and optimizer.
        static std::map<std::string, bool> said;
        if (!said[name + opt]) {
          said[name + opt] = true;
          for (const std::string &w : r.warnings) std::printf("  %s %s: warning: %s\n", name.c_str(), opt.c_str(), w.c_str());
          if (!r.optimizerNotes.empty())
            std::printf("  %s %s: %s\n", name.c_str(), opt.c_str(), r.optimizerNotes.c_str());
          if (r.hasNoiseFloor)
            std::printf("  %s: noise floor (half A vs B) mean dE %.3f, p99 dE %.3f, relL1 %.4f\n", name.c_str(),
                        r.noiseFloor.meanDeltaE, r.noiseFloor.p99DeltaE, r.noiseFloor.relL1);
        }
        Run run;
        run.lights = r.lightsAfter;
        run.within = r.withinBounds;
        run.m = r.checkMetrics;  // the decision metric: noise-aware estimate of the true change
        run.merged = r.fullMetrics;
        run.seconds = WallSeconds() - w0;
        csv.Row({name, opt, std::to_string(gens), std::to_string(gaSeed), std::to_string(before),
                 std::to_string(run.lights), std::to_string(ThesisLights(name, gens)), run.within ? "1" : "0",
                 Fmt("%.4f", run.m.meanDeltaE), Fmt("%.4f", run.m.p99DeltaE), Fmt("%.5f", run.m.relL1),
                 Fmt("%.6f", run.m.simpleDifference), Fmt("%.4f", run.merged.meanDeltaE), Fmt("%.3f", run.seconds)});
        return run;
      };

      Row sparse{name, "sparse", 0, before, -1, {}};
      sparse.runs.push_back(runOnce("sparse", 0, 0));
      rows.push_back(sparse);
      for (const std::string &g : flags.List("generations")) {
        int gens = std::stoi(g);
        Row row{name, "ga", gens, before, ThesisLights(name, gens), {}};
        for (const std::string &s : flags.List("seeds")) row.runs.push_back(runOnce("ga", gens, std::stoull(s)));
        rows.push_back(row);
        std::printf("  ga %4d generations done (%.0f s so far)\n", gens, WallSeconds() - t0);
        std::fflush(stdout);
      }
    }

    std::printf("\n%-11s %-7s %5s %-18s %7s %8s %8s %9s %10s %9s %7s %8s\n", "scene", "optim.", "gens", "lights (median [range])",
                "thesis", "mean dE", "p99 dE", "relL1", "simpleDiff", "merged dE", "bounds", "time s");
    std::ofstream dat(out / "lsc_thesis.dat");
    for (const Row &r : rows) {
      std::vector<double> lights, mean, p99, rel, sd, sec, merged;
      int within = 0;
      for (const Run &x : r.runs) {
        lights.push_back(x.lights);
        mean.push_back(x.m.meanDeltaE);
        p99.push_back(x.m.p99DeltaE);
        rel.push_back(x.m.relL1);
        sd.push_back(x.m.simpleDifference);
        merged.push_back(x.merged.meanDeltaE);
        sec.push_back(x.seconds);
        within += x.within;
      }
      double med = Median(lights), lo = *std::min_element(lights.begin(), lights.end()),
             hi = *std::max_element(lights.begin(), lights.end());
      std::string l = std::to_string(r.before) + " -> " + Fmt("%g", med) +
                      (r.runs.size() > 1 ? " [" + Fmt("%g", lo) + "-" + Fmt("%g", hi) + "]" : "");
      std::string th = r.thesis >= 0 ? std::to_string(r.before) + "->" + std::to_string(r.thesis) : "-";
      std::printf("%-11s %-7s %5s %-23s %7s %8.3f %8.3f %9.5f %10.6f %9.3f %3d/%-3zu %8.2f\n", r.scene.c_str(),
                  r.optimizer.c_str(), r.gens ? std::to_string(r.gens).c_str() : "-", l.c_str(), th.c_str(),
                  Median(mean), Median(p99), Median(rel), Median(sd), Median(merged), within, r.runs.size(), Median(sec));
      // Plot rows: thesis (no range), ga median [min, max], sparse.
      if (r.optimizer == "ga") {
        int sparseLights = 0;
        for (const Row &s : rows)
          if (s.scene == r.scene && s.optimizer == "sparse") sparseLights = s.runs[0].lights;
        double t = r.thesis >= 0 ? r.thesis : 0;
        dat << '"' << r.scene << "\\n" << r.gens << " gen.\" " << t << " " << t << " " << t << " " << med << " " << lo << " "
            << hi << " " << sparseLights << " " << sparseLights << " " << sparseLights << " " << r.before << " "
            << r.before << " " << r.before << "\n";
      }
    }
    std::printf("(metrics: the lsc's noise-aware estimate of the true change from the two half-sample sets, the "
                "decision metric; 'merged dE': plain mean deltaE on the merged buffers, noise included; 'bounds' = runs "
                "within lsc's perceptual bounds)\ntotal wall %.0f s; CSV %s\n", WallSeconds() - t0, (out / "lsc_thesis.csv").c_str());
    dat.close();
    {
      std::ofstream gp(out / "lsc_thesis.gp");
      gp << "set terminal pngcairo size 1100,480 font 'sans,9' noenhanced\n"
         << "set output '" << (out / "lsc_thesis.png").string() << "'\n"
         << "set title 'Lights kept: thesis GA vs our GA (float, 15 chromosomes; median, range over seeds) vs sparse'\n"
         << "set style data histograms\nset style histogram errorbars gap 2 lw 1\nset style fill solid 0.8 border -1\n"
         << "set ylabel 'lights kept'\nset yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\nset grid ytics\nset key top left\nset bmargin 5\n"
         << "plot '" << (out / "lsc_thesis.dat").string()
         << "' using 11:12:13:xtic(1) title 'lights before' lc rgb '#bbbbbb', "
            "'' using 2:3:4 title 'thesis GA' lc rgb '#888888', "
            "'' using 5:6:7 title 'our GA' lc rgb '#d9534f', '' using 8:9:10 title 'sparse' lc rgb '#3a7dc9'\n";
    }
    Plot(out / "lsc_thesis.gp", out / "lsc_thesis.png");
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench_lsc_thesis: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
