// bench/speedup: the point of the LSC, time to quality. For every many-light
// scene the LSC (default optimizer "sparse", default bounds) rewrites the
// scene; the original and the rewritten scene are then rendered for the same
// CPU budget (bench_common.h: "Equal time") per integrator and compared with
// a long ground truth of the ORIGINAL (so the reduction's own deviation
// counts against it).
//
// Speed-up: Monte Carlo MSE falls as 1/time, so the time the original needs
// to reach the reduced scene's error is t * MSE_orig / MSE_reduced; the
// factor is MSE_orig / MSE_reduced at equal time (times the ratio of the CPU
// times the two images really got). The ground truth's own noise is left in
// both MSEs; it can only pull the factor towards 1. It is given for the 8-bit
// RMSE (ImageMagick compare) and for relMSE. "spp ratio" is the plain
// throughput gain (samples per pixel the reduced scene fits into the budget).
//
// Cost of the LSC: rendering its buffers (the scene's own integrator, --lsc-spp
// samples per pixel, two halves) + optimising + rewriting, in CPU seconds. A frame at this quality
// saves t * (1 - 1/speed-up), so the LSC pays for itself after
// ceil(cost / saving) frames (for an animation of that scene with the same
// lights, or a re-render).
//
//   bench_speedup [--time 2 --gt-time 40 --res-scale 0.5 --integrators path,bdpt,mlt]
#include "bench_common.h"
#include "lsc/light_source_cleaner.h"

using namespace lsc;
using namespace lsc::bench;

namespace {

struct Result {
  std::string scene, integrator;
  int before = 0, after = 0;
  double lscCpu = 0;
  int sppO = 0, sppR = 0;
  double cpuO = 0, cpuR = 0;
  ErrorPair eO, eR;
  double speedRmse = 0, speedRel = 0;
  double breakEven = -1;  // frames; < 0 = never
  std::string note;
};

}  // namespace

int main(int argc, char **argv) {
  Flags flags("bench_speedup", "Original vs LSC-rewritten scene: error at equal time, speed-up, break-even frames.");
  flags.Declare("scenes",
                "balls/balls_extra,dragon/dragon_extra,corridor/corridor_extra,cherry/cherry_extra,watch/watch_extra,"
                "luxballs33/luxballs33,dragon50/dragon50,fish100/fish100,demo/demo",
                "scenes as <dir>/<file stem> under scenes/");
  flags.Declare("integrators", "path,bdpt,mlt", "integrators (replacing the scene's Integrator in memory)");
  flags.Declare("strategy", "power", "light-sampling strategy for path/bdpt");
  flags.Declare("optimizer", "sparse", "LSC optimizer");
  flags.Declare("lsc-spp", "128", "samples per pixel of the LSC's buffers (-1: the scene's sampler)");
  DeclareEqualTimeFlags(&flags, "film resolution scale (for the LSC's buffers too)",
                        "render seed (ground truth uses seed + 1000, the LSC's buffers seed + 2000)", "speedup");
  int code = 0;
  if (!flags.Parse(argc, argv, &code)) return code;
  try {
    const EqualTimeSetup setup(flags);
    const int threads = setup.threads;
    const double budget = setup.budget, gtBudget = setup.gtBudget, scale = setup.scale;
    const uint64_t seed = setup.seed;
    const fs::path &out = setup.out;
    std::printf("bench_speedup: %s\n", MachineLine().c_str());
    std::printf("equal time: %.1f CPU s of render phase per image (%g s at %d threads); ground truth (original, path) "
                "%.0f CPU s; resolution x%g; LSC: %s, default bounds\n\n",
                budget, setup.seconds, threads, gtBudget, scale, flags.Str("optimizer").c_str());
    Csv csv(out / "speedup.csv");
    csv.Row({"scene", "integrator", "lights_before", "lights_after", "lsc_cpu_s", "spp_orig", "spp_reduced",
             "cpu_orig_s", "cpu_reduced_s", "rmse_orig", "rmse_reduced", "relmse_orig", "relmse_reduced",
             "speedup_rmse", "speedup_relmse", "spp_ratio", "break_even_frames", "note"});
    std::vector<Result> results;
    std::vector<std::string> fallbacks;
    const char *hdr = "%-11s %-5s %8s %8s %10s %19s %8s %8s %8s %9s\n";
    std::printf(hdr, "scene", "integ", "lights", "LSC CPUs", "spp o/r", "RMSE orig/reduced", "speedup", "(relMSE)",
                "spp x", "break-even");

    for (const std::string &spec : flags.List("scenes")) {
      fs::path file = RepoRoot() / "scenes" / (spec + ".pbrt");
      std::string label = fs::path(spec).filename().string();
      auto orig = LoadScene(file);
      ScaleResolution(orig.get(), scale);

      // The LSC, as `lsc-pbrt --lsc` runs it: buffers with the scene's own
      // integrator and sampler, optimise, rewrite (verification off: the
      // renders below are the verification).
      double c0 = CpuSeconds();
      int spp = flags.Int("lsc-spp");
      if (spp <= 0) spp = IntParam(orig->sampler.params, "pixelsamples", 16);
      TimedRender buf = RenderScene(*orig, spp, seed + 2000, threads, /*halves=*/true);
      LscOptions o;
      o.optimizer = flags.Str("optimizer");
      o.outputPath = (out / (label + ".lsc.pbrt")).string();
      o.verify = false;
      o.writeReport = false;
      LscResult lsc = LightSourceCleaner(o).Run(*orig, buf.image, BenchLscRenderer(threads));
      buf.image = LightGroupImage();
      for (const std::string &w : lsc.warnings) std::printf("%s: LSC warning: %s\n", label.c_str(), w.c_str());
      double lscCpu = CpuSeconds() - c0;
      auto reduced = LoadScene(o.outputPath);
      ScaleResolution(reduced.get(), scale);
      std::printf("%s: LSC %d -> %d lights (%s bounds, mean dE %.3f) in %.1f CPU s; wrote %s\n", label.c_str(),
                  lsc.lightsBefore, lsc.lightsAfter, lsc.withinBounds ? "within" : "NOT within",
                  lsc.fullMetrics.meanDeltaE, lscCpu, o.outputPath.c_str());

      double gtCpu = 0;
      bool cached = false;
      LightGroupImage gtImg = SceneGroundTruth(*orig, label, scale, gtBudget, threads, seed + 1000, &gtCpu, &cached);
      std::vector<float> gt = gtImg.Combine();
      WritePng(out / (label + "_gt.png"), gtImg.Width(), gtImg.Height(), gt);
      std::printf("%s: ground truth %lld spp%s\n", label.c_str(), (long long)gtImg.samplesPerPixel,
                  cached ? " (cached)" : (" (" + Fmt("%.0f", gtCpu) + " CPU s)").c_str());
      gtImg = LightGroupImage();

      for (const std::string &integ : flags.List("integrators")) {
        Result r;
        r.scene = label;
        r.integrator = integ;
        r.before = lsc.lightsBefore;
        r.after = lsc.lightsAfter;
        r.lscCpu = lscCpu;
        if (!CheckIntegrator(integ, &fallbacks)) {
          r.note = "falls back to path";
          if (!setup.runFallbacks) {
            std::printf(hdr, label.c_str(), integ.c_str(), "-", "-", "-", "n/a (falls back to path)", "", "", "", "");
            csv.Row({label, integ, std::to_string(r.before), std::to_string(r.after), Fmt("%.2f", lscCpu), "", "", "",
                     "", "", "", "", "", "", "", "", "", "not available: falls back to path"});
            continue;
          }
        }
        EqualTimePair pair = RenderPairForCpuBudget(*orig, *reduced, integ, flags.Str("strategy"), setup, gt, gt,
                                                    out / (label + "_" + integ + "_orig.png"),
                                                    out / (label + "_" + integ + "_reduced.png"));
        const TimedRender &ro = pair.a, &rr = pair.b;
        r.sppO = ro.spp;
        r.sppR = rr.spp;
        r.cpuO = ro.renderCpu;
        r.cpuR = rr.renderCpu;
        r.eO = pair.eA;
        r.eR = pair.eB;
        // MSE per unit of time; time differences between the two renders
        // are folded in (MSE * t is the inverse efficiency).
        // Raw ratios: the ground truth's own noise adds the same to both MSEs,
        // so it can only pull the factor towards 1 (it has ~20x the samples).
        // (Its half-vs-half difference is no estimate of it: with halton the
        // even and odd samples of a pixel lie in different halves of it.)
        r.speedRmse = (r.eO.rmse8 * r.eO.rmse8 * std::max(1e-3, ro.renderCpu)) /
                      (std::max(1e-12, r.eR.rmse8 * r.eR.rmse8) * std::max(1e-3, rr.renderCpu));
        r.speedRel = (r.eO.relMse * std::max(1e-3, ro.renderCpu)) / (std::max(1e-12, r.eR.relMse) * std::max(1e-3, rr.renderCpu));
        double saving = budget * (1 - 1 / r.speedRmse);
        r.breakEven = saving > 0 ? std::ceil(lscCpu / saving) : -1;
        if (r.after == r.before) {
          // Nothing removed: the two scenes render the same; the factor is measurement noise.
          r.note = "no light removed (same scene): factor is noise";
          r.breakEven = -1;
        }
        std::printf(hdr, label.c_str(), integ.c_str(), (std::to_string(r.before) + "->" + std::to_string(r.after)).c_str(),
                    Fmt("%.1f", lscCpu).c_str(), (std::to_string(r.sppO) + "/" + std::to_string(r.sppR)).c_str(),
                    (Fmt("%.5f", r.eO.rmse8) + "/" + Fmt("%.5f", r.eR.rmse8)).c_str(),
                    (Fmt("%.2f", r.speedRmse) + "x").c_str(), (Fmt("%.2f", r.speedRel) + "x").c_str(),
                    Fmt("%.2f", double(r.sppR) / std::max(1, r.sppO)).c_str(),
                    r.after == r.before ? "n/a" : r.breakEven < 0 ? "never" : Fmt("%.0f", r.breakEven).c_str());
        if (!r.note.empty()) std::printf("%11s (%s)\n", "", r.note.c_str());
        std::fflush(stdout);
        csv.Row({label, integ, std::to_string(r.before), std::to_string(r.after), Fmt("%.2f", lscCpu),
                 std::to_string(r.sppO), std::to_string(r.sppR), Fmt("%.2f", r.cpuO), Fmt("%.2f", r.cpuR),
                 Fmt("%.6f", r.eO.rmse8), Fmt("%.6f", r.eR.rmse8), Fmt("%.4e", r.eO.relMse), Fmt("%.4e", r.eR.relMse),
                 Fmt("%.3f", r.speedRmse), Fmt("%.3f", r.speedRel), Fmt("%.3f", double(r.sppR) / std::max(1, r.sppO)),
                 r.after == r.before ? "n/a" : r.breakEven < 0 ? "never" : Fmt("%.0f", r.breakEven), r.note});
        results.push_back(r);
      }
    }
    PrintFallbacks(fallbacks, "rows", setup.runFallbacks ? "path renders" : "skipped");
    std::printf("speed-up = (MSE x CPU time) of the original / that of the reduced scene; break-even = LSC CPU s / CPU s saved per frame at this quality\n");
    std::printf("total wall %.0f s; CSV %s\n", WallSeconds() - setup.t0, (out / "speedup.csv").c_str());
    {
      std::ofstream dat(out / "speedup.dat");
      for (const Result &r : results)
        dat << '"' << r.scene << "\\n" << r.integrator << "\" " << r.speedRmse << " " << r.speedRel << " "
            << double(r.sppR) / std::max(1, r.sppO) << "\n";
      std::ofstream gp(out / "speedup.gp");
      gp << "set terminal pngcairo size " << std::max(800, 95 * int(results.size()) + 200) << ",480 font 'sans,9' noenhanced\n"
         << "set output '" << (out / "speedup.png").string() << "'\n"
         << "set title 'LSC speed-up at equal error (original vs rewritten scene, " << Fmt("%g", setup.seconds)
         << " s x " << threads << " threads per render)'\n"
         << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
         << "set ylabel 'speed-up factor'\nset yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\nset grid ytics\nset key top left\nset bmargin 5\n"
         << "set arrow from graph 0, first 1 to graph 1, first 1 nohead dt 2 lc rgb 'black'\n"
         << "plot '" << (out / "speedup.dat").string()
         << "' using 2:xtic(1) title 'speed-up (8-bit RMSE)' lc rgb '#3a7dc9', '' using 3 title 'speed-up (relMSE)' "
            "lc rgb '#5cb85c', '' using 4 title 'spp ratio' lc rgb '#f0ad4e'\n";
    }
    Plot(out / "speedup.gp", out / "speedup.png");
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench_speedup: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
