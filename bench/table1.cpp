// bench/table1: the thesis's Table 1, "fewer lights render better in equal
// time", on our five study scenes.
//
// For every study scene (useful lights only vs the same + 17 unnecessary
// lights), integrator and light-sampling strategy, both variants are rendered
// for the same CPU budget (bench_common.h: "Equal time") and compared with a
// long ground truth:
//   RMSE   = ImageMagick's `compare -metric RMSE` on the 8-bit sRGB PNGs
//            (the normalised value it prints in parentheses):
//            sqrt(sum over pixels and R,G,B of ((a - b) / 255)^2 / (3 * pixels))
//   relMSE = mean over pixels and channels of (x - r)^2 / (r^2 + 1e-2), HDR.
// Ground truth: one long path-traced render of the _extra variant with light
// groups (each light is its own group); the useful variant's ground truth is
// the sum of its lights' groups in that same render (light transport is
// linear, and the _extra file is the useful file plus 17 lights appended), so
// one render serves both.
//
//   bench_table1 [--time 2 --gt-time 40 --res-scale 0.5 --scenes balls,... ]
#include "bench_common.h"

using namespace lsc;
using namespace lsc::bench;

namespace {

struct Cell {
  std::string scene, integrator, strategy, note;
  int lightsFew = 0, lightsMany = 0;
  TimedRender few, many;
  ErrorPair eFew, eMany;
};

}  // namespace

int main(int argc, char **argv) {
  Flags flags("bench_table1", "The thesis's Table 1: useful lights only vs +17 unnecessary lights, equal render time.");
  flags.Declare("scenes", "balls,dragon,corridor,cherry,watch", "study scenes (scenes/<name>/<name>[_extra].pbrt)");
  flags.Declare("cells", "path:spatial,path:power,path:uniform,bdpt:power,mlt:-",
                "integrator:lightsamplestrategy pairs (replacing the scene's Integrator in memory; - = default)");
  DeclareEqualTimeFlags(&flags, "film resolution scale (scenes are 400x300)",
                        "render seed (ground truth uses seed + 1000)", "table1");
  int code = 0;
  if (!flags.Parse(argc, argv, &code)) return code;
  try {
    const EqualTimeSetup setup(flags);
    const int threads = setup.threads;
    const double budget = setup.budget, gtBudget = setup.gtBudget, scale = setup.scale;
    const uint64_t seed = setup.seed;
    const fs::path &out = setup.out;
    std::printf("bench_table1: %s\n", MachineLine().c_str());
    std::printf("equal time: %.1f CPU s of render phase per image (%g s at %d threads); ground truth %.0f CPU s; "
                "resolution x%g\n",
                budget, setup.seconds, threads, gtBudget, scale);
    std::printf("RMSE = ImageMagick compare -metric RMSE (normalised) on 8-bit sRGB; relMSE on HDR (eps 1e-2)\n\n");

    Csv csv(out / "table1.csv");
    csv.Row({"scene", "integrator", "strategy", "lights_few", "lights_many", "spp_few", "spp_many", "cpu_few_s",
             "cpu_many_s", "wall_few_s", "wall_many_s", "rmse_few", "rmse_many", "relmse_few", "relmse_many",
             "many_worse", "note"});
    std::vector<Cell> cells;
    std::vector<std::string> fallbacks;
    const char *hdr = "%-9s %-5s %-8s %7s %11s %13s %17s %19s %6s\n";
    std::printf(hdr, "scene", "integ", "strategy", "lights", "spp f/m", "CPU s f/m", "RMSE few/many", "relMSE few/many",
                "many>");

    for (const std::string &name : flags.List("scenes")) {
      fs::path dir = RepoRoot() / "scenes" / name;
      auto few = LoadScene(dir / (name + ".pbrt"));
      auto many = LoadScene(dir / (name + "_extra.pbrt"));
      ScaleResolution(few.get(), scale);
      ScaleResolution(many.get(), scale);
      const int nFew = int(few->lights.size()), nMany = int(many->lights.size());
      if (nMany != nFew + 17)
        std::printf("warning: %s: %d vs %d lights (expected +17)\n", name.c_str(), nFew, nMany);
      for (int i = 0; i < std::min(nFew, nMany); ++i)
        if (few->lights[size_t(i)].type != many->lights[size_t(i)].type)
          throw std::runtime_error(name + ": light " + std::to_string(i) + " differs between the variants");

      // Ground truth.
      double gtCpu = 0;
      bool cached = false;
      LightGroupImage gt = SceneGroundTruth(*many, name + "_extra", scale, gtBudget, threads, seed + 1000, &gtCpu, &cached);
      std::vector<float> gtMany = gt.Combine();
      std::vector<float> gtFew = CombineLights(gt, [&](int l) { return l < nFew; });
      ErrorPair extraContribution = Errors(gtFew, gtMany);
      WritePng(out / (name + "_gt.png"), gt.Width(), gt.Height(), gtMany);
      std::printf("%s: %dx%d, %d / %d lights; ground truth %lld spp%s; the 17 lights' contribution RMSE %.5f\n",
                  name.c_str(), gt.Width(), gt.Height(), nFew, nMany, (long long)gt.samplesPerPixel,
                  cached ? " (cached)" : (" (" + Fmt("%.0f", gtCpu) + " CPU s)").c_str(), extraContribution.rmse8);

      for (const std::string &spec : flags.List("cells")) {
        std::string integ = spec.substr(0, spec.find(':'));
        std::string strat = spec.find(':') == std::string::npos ? "-" : spec.substr(spec.find(':') + 1);
        bool available = CheckIntegrator(integ, &fallbacks);
        if (!available) {
          std::string msg = integ + " is not available in this build: Integrator \"" + integ +
                            "\" falls back to path with a warning";
          if (!setup.runFallbacks) {
            std::printf(hdr, name.c_str(), integ.c_str(), strat.c_str(), "-", "-", "-", "n/a (falls back to path)", "",
                        "");
            csv.Row({name, integ, strat, std::to_string(nFew), std::to_string(nMany), "", "", "", "", "", "", "", "",
                     "", "", "", msg});
            continue;
          }
        }
        {
          Cell c;
          c.scene = name;
          c.integrator = integ;
          c.strategy = strat;
          c.lightsFew = nFew;
          c.lightsMany = nMany;
          if (!available) c.note = "falls back to path";
          std::string tag = name + "_" + integ + "_" + strat;
          EqualTimePair pair = RenderPairForCpuBudget(*few, *many, integ, strat == "-" ? "" : strat, setup, gtFew,
                                                      gtMany, out / (tag + "_few.png"), out / (tag + "_many.png"));
          c.few = std::move(pair.a);
          c.many = std::move(pair.b);
          c.eFew = pair.eA;
          c.eMany = pair.eB;
          bool worse = c.eMany.rmse8 > c.eFew.rmse8;
          std::printf(hdr, name.c_str(), integ.c_str(), (strat + (available ? "" : "*")).c_str(),
                      (std::to_string(nFew) + "/" + std::to_string(nMany)).c_str(),
                      (std::to_string(c.few.spp) + "/" + std::to_string(c.many.spp)).c_str(),
                      (Fmt("%.1f", c.few.renderCpu) + "/" + Fmt("%.1f", c.many.renderCpu)).c_str(),
                      (Fmt("%.5f", c.eFew.rmse8) + " / " + Fmt("%.5f", c.eMany.rmse8)).c_str(),
                      (Fmt("%.3e", c.eFew.relMse) + " / " + Fmt("%.3e", c.eMany.relMse)).c_str(), worse ? "yes" : "no");
          std::fflush(stdout);
          csv.Row({name, integ, strat, std::to_string(nFew), std::to_string(nMany), std::to_string(c.few.spp),
                   std::to_string(c.many.spp), Fmt("%.2f", c.few.renderCpu), Fmt("%.2f", c.many.renderCpu),
                   Fmt("%.2f", c.few.wall), Fmt("%.2f", c.many.wall), Fmt("%.6f", c.eFew.rmse8),
                   Fmt("%.6f", c.eMany.rmse8), Fmt("%.4e", c.eFew.relMse), Fmt("%.4e", c.eMany.relMse),
                   worse ? "1" : "0", c.note});
          c.few.image = LightGroupImage();
          c.many.image = LightGroupImage();
          cells.push_back(std::move(c));
        }
      }
    }

    int worse = 0, worseRel = 0;
    for (const Cell &c : cells) {
      worse += c.eMany.rmse8 > c.eFew.rmse8;
      worseRel += c.eMany.relMse > c.eFew.relMse;
    }
    std::printf("\nthesis (Table 1): many-lights RMSE > fewer-lights RMSE in every cell but one\n");
    std::printf("here:             many-lights RMSE > fewer-lights RMSE in %d of %d cells (relMSE: %d of %d)\n", worse,
                int(cells.size()), worseRel, int(cells.size()));
    PrintFallbacks(fallbacks, "cells", setup.runFallbacks ? "path renders, marked *" : "skipped");
    std::printf("total wall %.0f s; CSV %s\n", WallSeconds() - setup.t0, (out / "table1.csv").c_str());

    // Plot: RMSE per cell, fewer vs many lights.
    {
      std::ofstream dat(out / "table1.dat");
      for (const Cell &c : cells)
        dat << '"' << c.scene << "\\n" << c.integrator << " " << c.strategy << "\" " << c.eFew.rmse8 << " "
            << c.eMany.rmse8 << "\n";
      std::ofstream gp(out / "table1.gp");
      gp << "set terminal pngcairo size " << std::max(800, 90 * int(cells.size()) + 200) << ",480 font 'sans,9' noenhanced\n"
         << "set output '" << (out / "table1.png").string() << "'\n"
         << "set title 'Table 1: RMSE vs ground truth at equal render time (" << Fmt("%g", setup.seconds)
         << " s x " << threads << " threads); thesis: many > few in all cells but one'\n"
         << "set style data histograms\nset style histogram clustered gap 1\nset style fill solid 0.8 border -1\n"
         << "set ylabel 'RMSE (ImageMagick, 8-bit sRGB)'\nset yrange [0:*]\nset offsets 0, 0, graph 0.08, 0\nset grid ytics\nset key top left\n"
         << "set xtics font 'sans,8'\nset bmargin 5\n"
         << "plot '" << (out / "table1.dat").string()
         << "' using 2:xtic(1) title 'useful lights only' lc rgb '#3a7dc9', '' using 3 title '+17 unnecessary lights' "
            "lc rgb '#d9534f'\n";
    }
    Plot(out / "table1.gp", out / "table1.png");
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench_table1: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
