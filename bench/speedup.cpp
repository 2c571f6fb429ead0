// bench/speedup: the point of the LSC, time to quality, as a user gets it.
//
// For every many-light scene and integrator, the LSC runs as `lsc-pbrt --lsc`
// does (default objective "time", auto samples, verification on) and writes
// the rewritten scene. Then its claim is checked three ways:
//
//   predicted  the LSC's own prediction from its pilot renders
//   measured   the LSC's verification renders (half-sample variances, CPU times)
//   vs truth   independent renders of the original and the rewritten scene at
//              the scene's own settings (K seeds each): relMSE against the
//              noise-free original = variance + squared change. The variance
//              is the per-pixel sample variance over the K seeds (unbiased,
//              whatever the sampler: QMC or not, each seed is one draw of the
//              whole render), the squared change b^2 the product of the two
//              half-sample sets of a long ground truth of the ORIGINAL with
//              light groups (D_A . D_B: unbiased, its noise does not add), so
//              the reduction's deviation counts against it. The ground truth
//              only normalises (relMSE's 1 / (I^2 + 0.01)).
//   pbrt-v3    pbrt-v3 ($PBRT_V3) has no seed: its runs differ only in time,
//              so its variance is one render's squared difference from the
//              mean of lsc-pbrt's K renders of the same file, minus that
//              mean's own variance (v / K, known from the seeds): pbrt-v3
//              and lsc-pbrt render the same expectation (bench_parity)
//
// All are the equal-quality speed-up of equal_quality_time.h:
//   (v_O c_O) / (v_R c_R) x (1 - b^2 N / v_O),  v = N (relMSE - b^2)
// with c the CPU seconds of the render phase per sample (pbrt-v3: wall
// seconds of the process, alternating runs, median of 3; its threads are
// the same as ours). The LSC's total cost (its renders) and its break-even
// in frames are printed too.
//
//   bench_speedup [--scenes demo/demo,...] [--integrators scene,bdpt] [--gt-time 40] [--seeds 3]
#include <cstdlib>
#include <stdexcept>
#include <vector>

#include <zlib.h>

#include "bench_common.h"
#include "lsc/equal_quality_time.h"
#include "lsc/group_basis.h"
#include "lsc/light_source_cleaner.h"
#include "lsc/lsc_settings.h"
#include "lsc/metrics.h"
#include "parser/parser.h"

using namespace lsc;
using namespace lsc::bench;

namespace {

struct Row {
  std::string scene, integrator;
  int before = 0, after = 0;
  double lscCpu = 0;
  int lscSpp = 0;
  double predicted = 0, predictedLow = 0, predictedHigh = 0;
  double measured = 0, measuredLow = 0, measuredHigh = 0;
  double truth = 0, truthLow = 0, truthHigh = 0;
  double pbrt = -1;  // < 0: not run
  double bias2 = 0;  // unbiased (ground truth half products)
  double bias2Naive = 0;  // |D|^2 of the merged ground truth (its noise included)
  double naive = 0;       // vs truth the former way: relMSE vs the ground truth minus its noise
  double gtNoise = 0;  // relMSE of the ground truth's own noise (subtracted)
  double breakEven = -1;
  bool reduced = false;  // a rewritten scene was written and checked
  std::string note;
};

// Per-light scales of a rewritten scene relative to the original: 0 for a
// removed light, the "scale" ratio otherwise, read from the LSC's result.
std::vector<float> GroupScalesFor(const LightGroupImage &gt, const LscResult &r) {
  std::vector<float> s(size_t(gt.NumGroups()), 1.f);
  for (int g = 0; g < gt.NumGroups(); ++g) {
    const std::vector<int> &lights = gt.Groups()[size_t(g)].lights;
    if (!lights.empty() && size_t(lights[0]) < r.lightScales.size()) s[size_t(g)] = r.lightScales[size_t(lights[0])];
  }
  return s;
}

// pbrt-v3 on a scene description: written out by FormatScene (Include
// expanded, resolution as given), rendered with --outfile, timed.
struct PbrtRun {
  bool ok = false;
  double wall = 0;
  std::vector<float> rgb;
  std::string error;
};
// pbrt-v3 reads .ply, not .ply.gz. Every quoted "<path>.ply.gz" of the
// scene text (relative to `dir`, where the run's scene links resolve it) is
// decompressed once into dir/pbrt_v3_ply/ under a flattened name and the
// text names that copy instead: both programs render the same meshes, and
// nothing is written into scenes/ (the links point there).
bool WithPlainPly(std::string *text, const fs::path &dir, std::string *error) {
  const std::string suffix = ".ply.gz\"";
  for (size_t end = text->find(suffix); end != std::string::npos; end = text->find(suffix, end)) {
    const size_t open = text->rfind('"', end);
    if (open == std::string::npos) return false;
    const std::string rel = text->substr(open + 1, end + 3 - open);  // up to ".ply"
    std::string flat;
    for (char c : rel) flat += (c == '/' || c == '\\' || c == '.') ? '_' : c;
    const fs::path plain = dir / "pbrt_v3_ply" / (flat + ".ply");
    if (!fs::exists(plain)) {
      fs::create_directories(plain.parent_path());
      const fs::path gz = dir / (rel + ".gz");
      gzFile in = gzopen(gz.string().c_str(), "rb");
      if (!in) {
        *error = "cannot open " + gz.string();
        return false;
      }
      const fs::path tmp = plain.string() + ".tmp";
      std::ofstream out(tmp, std::ios::binary);
      std::vector<char> buf(1 << 20);
      int n;
      while ((n = gzread(in, buf.data(), unsigned(buf.size()))) > 0) out.write(buf.data(), n);
      gzclose(in);
      out.close();
      if (n < 0 || !out) {
        *error = "cannot decompress " + gz.string();
        return false;
      }
      fs::rename(tmp, plain);
    }
    const std::string replacement = fs::relative(plain, dir).string();
    text->replace(open + 1, end + suffix.size() - 1 - (open + 1), replacement);
    end = open + 1 + replacement.size();
  }
  return true;
}

PbrtRun RunPbrtV3(const std::string &pbrt, const SceneDescription &scene, const fs::path &dir, const std::string &name,
                  int threads) {
  PbrtRun r;
  const fs::path file = dir / (name + ".pbrt"), exr = dir / (name + ".exr");
  {
    std::string text = FormatScene(scene);
    if (!WithPlainPly(&text, dir, &r.error)) return r;
    std::ofstream os(file);
    os << text;
  }
  const std::string cmd = "'" + pbrt + "' --quiet --nthreads " + std::to_string(threads) + " --outfile '" +
                          exr.string() + "' '" + file.string() + "' > '" + (dir / (name + ".log")).string() + "' 2>&1";
  const double w0 = WallSeconds();
  const int rc = std::system(cmd.c_str());
  r.wall = WallSeconds() - w0;
  if (rc != 0) {
    r.error = "pbrt-v3 exit " + std::to_string(rc) + " (see " + (dir / (name + ".log")).string() + ")";
    return r;
  }
  Image img;
  std::string err;
  if (!ReadImage(exr.string(), &img, &err, false) || img.channels < 3) {  // linear EXR: no sRGB decoding
    r.error = "cannot read pbrt-v3's output: " + err;
    return r;
  }
  r.rgb.resize(size_t(img.width) * img.height * 3);
  for (size_t p = 0; p < size_t(img.width) * img.height; ++p)
    for (int c = 0; c < 3; ++c) r.rgb[3 * p + c] = img.pixels[p * size_t(img.channels) + size_t(c)];
  r.ok = true;
  return r;
}

// The squared change b^2 (relMSE units) that `scales` make to the noise-free
// image, from the ground truth's two independent halves: mean of
// D_A . D_B / (I^2 + 0.01), D_h = half h at the scales - half h at 1.
// Unbiased (the halves' noise is independent), unlike |D|^2 of the merged
// image, to which the removed groups' noise adds.
double HalfProductChange(const LightGroupImage &gt, const std::vector<float> &scales, const std::vector<float> &ref) {
  if (gt.NumHalves() < 2) return RelMse(gt.Combine(scales), ref);
  std::vector<float> d[2];
  for (int h = 0; h < 2; ++h) {
    GroupImageView view(gt, h);
    const std::vector<float> changed = view.Combine(scales), beauty = view.Beauty();
    d[h].resize(changed.size());
    for (size_t i = 0; i < changed.size(); ++i) d[h][i] = changed[i] - beauty[i];
  }
  double sum = 0;
  for (size_t i = 0; i < ref.size(); ++i) sum += double(d[0][i]) * d[1][i] / (double(ref[i]) * ref[i] + 0.01);
  return std::max(0.0, sum / double(ref.size()));
}

std::vector<float> MeanOf(const std::vector<std::vector<float>> &renders) {
  std::vector<float> m(renders.empty() ? 0 : renders[0].size(), 0.f);
  for (const std::vector<float> &r : renders)
    for (size_t i = 0; i < m.size(); ++i) m[i] += r[i] / float(renders.size());
  return m;
}

// relMSE of x around c, normalised by the ground truth's I^2 + 0.01.
double RelMseAround(const std::vector<float> &x, const std::vector<float> &c, const std::vector<float> &gt) {
  double sum = 0;
  for (size_t i = 0; i < gt.size(); ++i) {
    const double d = double(x[i]) - c[i];
    sum += d * d / (double(gt[i]) * gt[i] + 0.01);
  }
  return gt.empty() ? 0 : sum / double(gt.size());
}

}  // namespace

int main(int argc, char **argv) {
  Flags flags("bench_speedup", "Predicted vs measured equal-quality speed-up of the LSC's answers, in lsc-pbrt and pbrt-v3.");
  flags.Declare("scenes",
                "balls/balls_extra,dragon/dragon_extra,corridor/corridor_extra,cherry/cherry_extra,watch/watch_extra,"
                "luxballs33/luxballs33,dragon50/dragon50,fish100/fish100,demo/demo",
                "scenes as <dir>/<file stem> under scenes/, or paths of .pbrt files");
  flags.Declare("integrators", "scene", "integrators: 'scene' = the scene's own, or names (path,bdpt,...)");
  flags.Declare("seeds", "3", "independent renders per scene file for the check against the ground truth");
  flags.Declare("lsc-flags", "", "LSC settings as name=value,... (e.g. max-spp=256)");
  flags.Declare("pbrt-runs", "3", "pbrt-v3 runs per scene file (alternating, median wall time); 0 = skip");
  DeclareEqualTimeFlags(&flags, "film resolution scale", "render seed (ground truth seed + 1000)", "speedup");
  int code = 0;
  if (!flags.Parse(argc, argv, &code)) return code;
  try {
    const EqualTimeSetup setup(flags);
    const int threads = setup.threads;
    const double scale = setup.scale;
    const char *pbrtEnv = std::getenv("PBRT_V3");
    const std::string pbrt = pbrtEnv ? pbrtEnv : "";
    const int pbrtRuns = flags.Int("pbrt-runs");
    std::printf("bench_speedup: %s\n", MachineLine().c_str());
    std::printf("resolution x%g, %d threads, ground truth %.0f CPU s (path, power), %d seeds per check; pbrt-v3: %s\n\n",
                scale, threads, setup.gtBudget, flags.Int("seeds"), pbrt.empty() ? "not set (PBRT_V3)" : pbrt.c_str());
    Csv csv(setup.out / "speedup.csv");
    csv.Row({"scene", "integrator", "lights_before", "lights_after", "lsc_spp", "lsc_cpu_s", "predicted", "predicted_low",
             "predicted_high", "measured", "measured_low", "measured_high", "vs_truth", "vs_truth_low", "vs_truth_high",
             "pbrt_v3", "bias2", "break_even_frames", "note"});
    std::vector<Row> rows;
    for (const std::string &spec : flags.List("scenes")) {
      // A bundled scene by <dir>/<stem>, or any scene file by its path
      // (bench/holdout_scenes.py's, a user's).
      const bool isFile = spec.size() > 5 && spec.compare(spec.size() - 5, 5, ".pbrt") == 0;
      const fs::path file = isFile ? fs::absolute(spec) : RepoRoot() / "scenes" / (spec + ".pbrt");
      const std::string label = isFile ? file.stem().string() : fs::path(spec).filename().string();
      if (!fs::exists(file)) throw std::runtime_error("bench_speedup: no scene file " + file.string());
      std::vector<std::string> integrators;
      for (const std::string &i : flags.List("integrators")) integrators.push_back(i);
      for (const std::string &integ : integrators) {
        auto orig = LoadScene(file);
        ScaleResolution(orig.get(), scale);
        if (integ != "scene") SetIntegrator(orig.get(), integ, "");
        const std::string itype = orig->integrator.type.empty() ? "path" : orig->integrator.type;
        Row row;
        row.scene = label;
        row.integrator = itype;
        // The scene as the LSC sees it (resolution and integrator changed in
        // memory): written out, so that the rewritten file can be read back.
        // The scene as it sits in scenes/ (its folder's entries and the
        // other scene folders linked), so that relative references such as
        // "geometry/x.ply" or "../dragon50/geometry/y.ply.gz" resolve.
        const fs::path root = setup.out / (label + "_" + itype), dir = root / file.parent_path().filename();
        fs::create_directories(dir);
        const fs::path input = dir / (label + ".pbrt");
        auto linkEntries = [](const fs::path &from, const fs::path &to, const fs::path &skip) {
          for (const fs::directory_entry &e : fs::directory_iterator(from)) {
            const fs::path link = to / e.path().filename();
            std::error_code ec;
            if (e.path() != skip && e.path().extension() != ".pbrt" && !fs::exists(fs::symlink_status(link, ec)))
              fs::create_symlink(fs::absolute(e.path()), link, ec);
          }
        };
        linkEntries(file.parent_path(), dir, {});
        linkEntries(file.parent_path().parent_path(), root, file.parent_path());
        {
          std::ofstream os(input);
          os << FormatScene(*orig);
        }
        auto scene = LoadScene(input);
        // ---- the LSC, as lsc-pbrt --lsc ----
        LscOptions o;
        o.outputPath = (dir / (label + ".lsc.pbrt")).string();
        o.sceneSpp = IntParam(scene->sampler.params, "pixelsamples", 16);
        o.seed = setup.seed;
        for (const std::string &kv : flags.List("lsc-flags")) {
          const size_t eq = kv.find('=');
          if (eq != std::string::npos) ApplyLscSetting(&o, kv.substr(0, eq), kv.substr(eq + 1));
        }
        const double c0 = CpuSeconds();
        LscResult r = LightSourceCleaner(o).Run(*scene, BenchLscRenderer(threads));
        row.lscCpu = CpuSeconds() - c0;
        row.before = r.lightsBefore;
        row.after = r.lightsAfter;
        row.lscSpp = r.totalSpp;
        const LscCandidate &ch = r.Chosen();
        row.predicted = ch.piloted ? ch.predictedSpeedup : 1;
        row.predictedLow = ch.piloted ? ch.predictedSpeedupLow : 1;
        row.predictedHigh = ch.piloted ? ch.predictedSpeedupHigh : 1;
        row.measured = r.verified ? r.measuredSpeedup : 1;
        row.measuredLow = r.verified ? r.measuredSpeedupLow : 1;
        row.measuredHigh = r.verified ? r.measuredSpeedupHigh : 1;
        std::printf("%s/%s: LSC %d -> %d lights in %.1f CPU s (%d spp, %s); %s\n", label.c_str(), itype.c_str(),
                    r.lightsBefore, r.lightsAfter, row.lscCpu, r.totalSpp, r.stopReason.c_str(), r.choiceReason.c_str());
        for (const std::string &w : r.warnings) std::printf("  LSC warning: %s\n", w.c_str());
        if (!r.reduced || r.rejected) {
          row.note = r.rejected ? "rejected by verification" : "no reduction (the original is the answer)";
          row.truth = row.truthLow = row.truthHigh = 1;
          rows.push_back(row);
          std::printf("  %s: speed-up 1 by definition\n", row.note.c_str());
          continue;
        }
        row.reduced = true;
        // ---- vs the ground truth ----
        double gtCpu = 0;
        bool cached = false;
        const LightGroupImage gtImg =
            SceneGroundTruth(*scene, label + "_" + itype, 1.0, setup.gtBudget, threads, setup.seed + 1000, &gtCpu, &cached);
        const std::vector<float> gt = gtImg.Combine();
        const std::vector<float> gtReduced = gtImg.Combine(GroupScalesFor(gtImg, r));
        row.bias2 = RelMse(gtReduced, gt);
        // The ground truth's own noise adds to every relMSE against it (its
        // errors are independent of the renders'): estimated from its two
        // halves, subtracted below. Without it a short ground truth pulls
        // every ratio towards 1.
        const double gtNoise =
            gtImg.NumHalves() >= 2
                ? VarianceFromHalves(gtImg, gt).perSample / double(std::max<int64_t>(1, gtImg.samplesPerPixel))
                : 0;
        row.gtNoise = gtNoise;
        auto reduced = LoadScene(o.outputPath);
        const int N = std::max(1, o.sceneSpp);
        double tO = 0, tR = 0;
        const int K = std::max(2, flags.Int("seeds"));
        std::vector<std::vector<float>> rendersO, rendersR;
        for (int k = 0; k < K; ++k) {
          TimedRender a = RenderScene(*scene, N, setup.seed + 10 + uint64_t(k), threads);
          TimedRender b = RenderScene(*reduced, N, setup.seed + 10 + uint64_t(k), threads);
          rendersO.push_back(a.image.Combine());
          rendersR.push_back(b.image.Combine());
          tO += a.renderCpu / K;
          tR += b.renderCpu / K;
        }
        const RenderVariance vO = VarianceOverSeeds(rendersO, gt, N), vR = VarianceOverSeeds(rendersR, gt, N);
        row.bias2Naive = row.bias2;
        row.bias2 = HalfProductChange(gtImg, GroupScalesFor(gtImg, r), gt);
        double naiveO = 0, naiveR = 0;  // the former estimate: relMSE vs the ground truth minus its noise
        for (int k = 0; k < K; ++k) {
          naiveO += std::max(1e-12, RelMse(rendersO[size_t(k)], gt) - gtNoise) / K;
          naiveR += std::max(1e-12, RelMse(rendersR[size_t(k)], gt) - gtNoise) / K;
        }
        row.naive = EqualQualitySpeedup({N * naiveO, 0}, tO / N, {N * std::max(1e-12, naiveR - row.bias2Naive), 0},
                                        tR / N, row.bias2Naive, 0, N, 0, 1.96)
                        .value;
        const Speedup st = EqualQualitySpeedup(vO, tO / N, vR, tR / N, row.bias2, 0, N, 0.05, 1.96);
        row.truth = st.value;
        row.truthLow = st.low;
        row.truthHigh = st.high;
        // ---- pbrt-v3 ----
        if (!pbrt.empty() && pbrtRuns > 0) {
          {
            std::vector<double> wO, wR;
            PbrtRun pO, pR;
            for (int k = 0; k < pbrtRuns; ++k) {  // alternating
              pO = RunPbrtV3(pbrt, *scene, dir, "pbrt_original", threads);
              pR = RunPbrtV3(pbrt, *reduced, dir, "pbrt_reduced", threads);
              if (!pO.ok || !pR.ok) break;
              wO.push_back(pO.wall);
              wR.push_back(pR.wall);
            }
            if (pO.ok && pR.ok && pO.rgb.size() == gt.size()) {
              std::sort(wO.begin(), wO.end());
              std::sort(wR.begin(), wR.end());
              const double eO = std::max(1e-12, RelMseAround(pO.rgb, MeanOf(rendersO), gt) - vO.perSample / N / K),
                           eR = std::max(1e-12, RelMseAround(pR.rgb, MeanOf(rendersR), gt) - vR.perSample / N / K);
              RenderVariance pvO{N * eO, 0}, pvR{N * eR, 0};
              row.pbrt = EqualQualitySpeedup(pvO, wO[wO.size() / 2] / N, pvR, wR[wR.size() / 2] / N, row.bias2, 0, N,
                                             0, 1.96).value;
            } else {
              row.note += "pbrt-v3 failed: " + (pO.ok ? pR.error : pO.error) + "; ";
            }
          }
        }
        const double frame = tO;  // the original at its settings, CPU s
        const double saving = frame * (1 - 1 / std::max(1e-9, row.truth));
        row.breakEven = saving > 0 ? std::ceil(r.renderCpuSeconds / saving) : -1;
        std::printf("  predicted %.2fx [%.2f, %.2f], measured %.2fx [%.2f, %.2f], vs truth %.2fx [%.2f, %.2f]%s; "
                    "b^2 %.2e (merged ground truth: %.2e), original's relMSE at its settings %.2e, reduced %.2e + b^2; "
                    "the former way (relMSE vs ground truth minus its noise %.2e): %.2fx; LSC renders %.1f CPU s, "
                    "break-even %s frames\n",
                    row.predicted, row.predictedLow, row.predictedHigh, row.measured, row.measuredLow, row.measuredHigh,
                    row.truth, row.truthLow, row.truthHigh,
                    row.pbrt >= 0 ? (", pbrt-v3 " + Fmt("%.2f", row.pbrt) + "x").c_str() : "", row.bias2,
                    row.bias2Naive, vO.perSample / N, vR.perSample / N, row.gtNoise, row.naive, r.renderCpuSeconds,
                    row.breakEven < 0 ? "never" : Fmt("%.0f", row.breakEven).c_str());
        std::fflush(stdout);
        rows.push_back(row);
      }
    }
    std::printf("\n| scene | integrator | lights | LSC spp | LSC CPU s | predicted | measured (verification) | vs ground truth "
                "| pbrt-v3 | break-even frames |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for (const Row &r : rows) {
      std::printf("| %s | %s | %d -> %d | %d | %.1f | %.2fx [%.2f, %.2f] | %.2fx [%.2f, %.2f] | %.2fx [%.2f, %.2f] | %s | "
                  "%s |%s\n",
                  r.scene.c_str(), r.integrator.c_str(), r.before, r.after, r.lscSpp, r.lscCpu, r.predicted,
                  r.predictedLow, r.predictedHigh, r.measured, r.measuredLow, r.measuredHigh, r.truth, r.truthLow,
                  r.truthHigh, r.pbrt >= 0 ? (Fmt("%.2f", r.pbrt) + "x").c_str() : "-",
                  r.breakEven < 0 ? "-" : Fmt("%.0f", r.breakEven).c_str(), r.note.empty() ? "" : (" " + r.note).c_str());
      csv.Row({r.scene, r.integrator, std::to_string(r.before), std::to_string(r.after), std::to_string(r.lscSpp),
               Fmt("%.2f", r.lscCpu), Fmt("%.3f", r.predicted), Fmt("%.3f", r.predictedLow), Fmt("%.3f", r.predictedHigh),
               Fmt("%.3f", r.measured), Fmt("%.3f", r.measuredLow), Fmt("%.3f", r.measuredHigh), Fmt("%.3f", r.truth),
               Fmt("%.3f", r.truthLow), Fmt("%.3f", r.truthHigh), r.pbrt >= 0 ? Fmt("%.3f", r.pbrt) : "",
               Fmt("%.3e", r.bias2), r.breakEven < 0 ? "" : Fmt("%.0f", r.breakEven), r.note});
    }
    std::printf("\nprediction error (predicted / vs truth - 1) where a reduction was chosen:");
    for (const Row &r : rows)
      if (r.reduced) std::printf(" %s %+.0f%%", r.scene.c_str(), 100 * (r.predicted / r.truth - 1));
    std::printf("\ntotal wall %.0f s; CSV %s\n", WallSeconds() - setup.t0, (setup.out / "speedup.csv").c_str());
  } catch (const std::exception &e) {
    std::fprintf(stderr, "bench_speedup: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
