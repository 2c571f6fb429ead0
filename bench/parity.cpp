// bench_parity: lsc-pbrt against the real pbrt-v3 on every renderable scene
// of ../shared/pbrt-v3-scenes, the ../shared/refs scenes and our own parity
// scenes, at reduced equal settings (bench/parity_corpus.h: the rows, the
// variants, the statistics; tests/README.md: the bounds).
//
//   PBRT_V3=/path/to/pbrt bench_parity --render-pbrt 1   # render what the cache lacks, then the table
//   bench_parity                                         # the table from the cache (rows without it: skipped)
//   bench_parity --rows cornell-box,refs/int-mlt --seeds 4
//
// pbrt-v3's renders go to the cache ($LSC_PARITY_CACHE, default
// ~/.cache/lsc-parity), keyed by the variant's text: a changed row renders
// again. The table: per row the integrator, pixels and sample count, the
// wall time of lsc's render (in process, the render phase included build)
// and of pbrt-v3's A (whole process), the per channel mean of lsc against
// R in percent with its largest |z|, pbrt-v3's A against R the same way,
// relMSE (per pixel) of lsc, A and B against R and lsc's excess over
// pbrt-v3's in spreads (z), the same for 8x8 block means, and the verdict.
#include <sys/wait.h>

#include <chrono>
#include <cstdio>
#include <fstream>

#include "bench_common.h"
#include "parity_corpus.h"

using namespace lsc;
using namespace lsc::parity;
namespace fs = std::filesystem;

namespace {

double Now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

std::string ShellQuote(const std::string &s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// Renders one variant with pbrt-v3 into the cache; false with *error.
bool RenderPbrt(const std::string &pbrt, const Variant &v, int threads, std::string *error) {
  fs::path file;
  if (!WriteVariantFile(v, &file, error)) return false;
  fs::create_directories(CacheDir() / "pbrt-v3");
  const fs::path out = CachedImage(v), tmp = out.string() + ".tmp.pfm", log = out.string() + ".log";
  std::string cmd = "cd " + ShellQuote(file.parent_path().string()) + " && " + ShellQuote(pbrt) + " --nthreads " +
                    std::to_string(threads) + " --outfile " + ShellQuote(tmp.string()) + " " +
                    ShellQuote(file.filename().string()) + " > " + ShellQuote(log.string()) + " 2>&1";
  double t0 = Now();
  int rc = std::system(cmd.c_str());
  double wall = Now() - t0;
  if (rc != 0 || !fs::exists(tmp)) {
    *error = "pbrt-v3 failed (exit " + std::to_string(WEXITSTATUS(rc)) + "), see " + log.string();
    return false;
  }
  fs::rename(tmp, out);
  std::ofstream info(CachedInfo(v));
  info << "wall_s " << wall << "\nthreads " << threads << "\npbrt " << pbrt << "\nspp " << v.spp << "\nscene "
       << file.string() << "\n";
  return true;
}

std::string Pct(double a, double b) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%+.2f", b != 0 ? 100 * (a / b - 1) : 0.0);
  return buf;
}

std::string G(double v, const char *f = "%.4g") {
  char buf[32];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

}  // namespace

int main(int argc, char **argv) {
  bench::Flags flags("bench_parity", "lsc-pbrt against pbrt-v3 on the corpus and refs scenes (bench/parity_corpus.h)");
  flags.Declare("rows", "", "comma-separated row ids or prefixes (default: all)");
  flags.Declare("render-pbrt", "0", "1: render the pbrt-v3 images the cache lacks ($PBRT_V3)");
  flags.Declare("lsc", "1", "0: only fill the cache, no lsc renders and no table");
  flags.Declare("threads", "2", "threads for both renderers");
  flags.Declare("seed", "1", "lsc's seed (the first of --seeds)");
  flags.Declare("seeds", "1", "lsc renders per row (seeds seed, seed+1, ...): the mean and spread of its statistics");
  flags.Declare("show", "0", "1: print the variants' texts (up to WorldBegin) instead of rendering");
  flags.Declare("csv", "bench/results/parity/parity.csv", "CSV output");
  int code = 0;
  if (!flags.Parse(argc, argv, &code)) return code;
  const std::vector<std::string> want = flags.List("rows");
  const bool renderPbrt = flags.Int("render-pbrt") != 0, doLsc = flags.Int("lsc") != 0;
  const int threads = flags.Int("threads"), nSeeds = std::max(1, flags.Int("seeds"));
  const uint64_t seed0 = uint64_t(flags.Int("seed"));
  const char *pbrtEnv = std::getenv("PBRT_V3");
  const std::string pbrt = pbrtEnv ? pbrtEnv : "";
  if (renderPbrt && (pbrt.empty() || !fs::exists(pbrt))) {
    std::fprintf(stderr, "bench_parity: --render-pbrt 1 needs PBRT_V3 (the pbrt-v3 binary); %s\n",
                 pbrt.empty() ? "it is unset" : ("no file " + pbrt).c_str());
    return 2;
  }
  if (!fs::exists(SharedDir())) {
    std::printf("bench_parity: %s is absent, nothing to do\n", SharedDir().string().c_str());
    return 0;
  }
  std::printf("cache: %s\n%s\n", CacheDir().string().c_str(), bench::MachineLine().c_str());
  fs::path csvPath = bench::RepoRoot() / flags.Str("csv");
  fs::create_directories(csvPath.parent_path());
  std::ofstream csv(csvPath);
  csv << "row,integrator,pixels,spp,lsc_s,pbrt_s,meanL_R,meanL_G,meanL_B,meanR_R,meanR_G,meanR_B,zmean_max,"
         "zmeanA_max,relL,relA,relB,zrel,blkL,blkA,blkB,zblk,verdict\n";
  std::printf("| row | integrator | pixels | spp | lsc [s] | pbrt-v3 [s] | mean lsc vs R [%%] (R,G,B) | max z | "
              "pbrt-v3 A vs R [%%] | max z | relMSE lsc | pbrt-v3 A | pbrt-v3 B | z | block relMSE lsc | A | B | z | "
              "verdict |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  int nOk = 0, nFail = 0, nDeliberate = 0, nSkipped = 0;
  for (const Row &row : Rows()) {
    if (!want.empty()) {
      bool match = false;
      for (const auto &w : want) match |= std::string(row.id).rfind(w, 0) == 0;
      if (!match) continue;
    }
    std::string error;
    if (!fs::exists(ScenePath(row))) {
      std::printf("| %s | skipped: %s is absent |\n", row.id, ScenePath(row).string().c_str());
      ++nSkipped;
      continue;
    }
    Variant a, b, r;
    if (!MakeVariant(row, Kind::A, &a, &error) || !MakeVariant(row, Kind::R, &r, &error) ||
        !MakeVariant(row, Kind::B, &b, &error)) {
      std::printf("| %s | error: %s |\n", row.id, error.c_str());
      ++nFail;
      continue;
    }
    const bool haveB = HasB(row, a);
    if (flags.Int("show")) {
      for (const Variant *v : {&a, &b, &r}) {
        if (v == &b && !haveB) continue;
        std::string head = v->text.substr(0, v->text.find("WorldBegin"));
        std::printf("---- %s %s (key %s, %s)\n%s\n", row.id, v == &a ? "A" : v == &b ? "B" : "R", v->key.c_str(),
                    fs::exists(CachedImage(*v)) ? "cached" : "not cached", head.c_str());
      }
      continue;
    }
    std::vector<const Variant *> need = {&a, &r};
    if (haveB) need.push_back(&b);
    bool missing = false;
    for (const Variant *v : need) {
      if (fs::exists(CachedImage(*v))) continue;
      if (renderPbrt) {
        std::fprintf(stderr, "pbrt-v3: %s %s ...\n", row.id, v == &a ? "A" : v == &b ? "B" : "R");
        if (!RenderPbrt(pbrt, *v, threads, &error)) {
          std::printf("| %s | error: %s |\n", row.id, error.c_str());
          missing = true;
          break;
        }
      } else {
        missing = true;
      }
    }
    if (missing) {
      if (error.empty()) std::printf("| %s | skipped: pbrt-v3's renders are not in the cache |\n", row.id);
      ++nSkipped;
      continue;
    }
    if (!doLsc) continue;
    Rgb A, B, R;
    if (!ReadRgb(CachedImage(a), &A, &error) || !ReadRgb(CachedImage(r), &R, &error) ||
        (haveB && !ReadRgb(CachedImage(b), &B, &error))) {
      std::printf("| %s | error: %s |\n", row.id, error.c_str());
      ++nFail;
      continue;
    }
    if (row.refFullFrame) R = Cut(R, a.xres, a.yres, a.crop);
    std::vector<Result> results;
    double lscSeconds = 0;
    for (int k = 0; k < nSeeds; ++k) {
      Rgb L, L0, L1;
      double s = 0, scaleErr = 0;
      if (!RenderLsc(a, seed0 + uint64_t(k), threads, &L, &L0, &L1, &s, &error, &scaleErr)) break;
      lscSeconds += s / nSeeds;
      if (L.w != A.w || L.h != A.h || R.w != A.w || R.h != A.h) {
        error = "image sizes differ: lsc " + std::to_string(L.w) + "x" + std::to_string(L.h) + ", pbrt-v3 A " +
                std::to_string(A.w) + "x" + std::to_string(A.h) + ", R " + std::to_string(R.w) + "x" +
                std::to_string(R.h);
        break;
      }
      results.push_back(Compare(L, L0, L1, A, haveB ? &B : nullptr, R, double(a.spp) / double(r.spp), scaleErr,
                                a.meansAgainstA));
    }
    if (int(results.size()) != nSeeds) {
      std::printf("| %s | error: %s |\n", row.id, error.c_str());
      ++nFail;
      continue;
    }
    // Several seeds: the table shows the first seed's row and the mean of
    // relL / zRel over the seeds in brackets.
    const Result &x = results[0];
    double zm = 0, zma = 0;
    for (int c = 0; c < 3; ++c) zm = std::max(zm, std::abs(x.zMean[c])), zma = std::max(zma, std::abs(x.zMeanA[c]));
    bool ok = MeansOk(x) && RelOk(x);
    std::string verdict = *row.deliberate ? (ok ? "deliberate (within bounds)" : "deliberate difference")
                                          : (ok ? "ok" : "**differs**");
    if (*row.deliberate) ++nDeliberate;
    else if (ok) ++nOk;
    else ++nFail;
    std::string relL = G(x.relL.value), zRel = G(x.zRel, "%.1f");
    if (nSeeds > 1) {
      double mr = 0, mz = 0;
      for (const auto &y : results) mr += y.relL.value / nSeeds, mz += y.zRel / nSeeds;
      relL += " [" + G(mr) + "]";
      zRel += " [" + G(mz, "%.1f") + "]";
    }
    double pbrtSeconds = CachedSeconds(a);
    std::printf("| %s | %s | %dx%d | %d | %.2f | %.2f | %s, %s, %s | %.1f | %s, %s, %s | %.1f | %s | %s | %s | %s | "
                "%s | %s | %s | %.1f | %s |\n",
                row.id, a.integrator.c_str(), A.w, A.h, a.spp, lscSeconds, pbrtSeconds,
                Pct(x.mL[0], a.meansAgainstA ? x.mA[0] : x.mR[0]).c_str(),
                Pct(x.mL[1], a.meansAgainstA ? x.mA[1] : x.mR[1]).c_str(),
                Pct(x.mL[2], a.meansAgainstA ? x.mA[2] : x.mR[2]).c_str(), zm, Pct(x.mA[0], x.mR[0]).c_str(),
                Pct(x.mA[1], x.mR[1]).c_str(), Pct(x.mA[2], x.mR[2]).c_str(), zma, relL.c_str(),
                G(x.relA.value).c_str(), x.haveB ? G(x.relB.value).c_str() : "-", zRel.c_str(),
                G(x.blkL.value).c_str(), G(x.blkA.value).c_str(), x.haveB ? G(x.blkB.value).c_str() : "-", x.zBlk,
                verdict.c_str());
    std::fflush(stdout);
    csv << row.id << "," << a.integrator << "," << A.w << "x" << A.h << "," << a.spp << "," << lscSeconds << ","
        << pbrtSeconds;
    for (int c = 0; c < 3; ++c) csv << "," << x.mL[c];
    for (int c = 0; c < 3; ++c) csv << "," << x.mR[c];
    csv << "," << zm << "," << zma << "," << x.relL.value << "," << x.relA.value << ","
        << (x.haveB ? x.relB.value : NAN) << "," << x.zRel << "," << x.blkL.value << "," << x.blkA.value << ","
        << (x.haveB ? x.blkB.value : NAN) << "," << x.zBlk << "," << verdict << "\n";
  }
  std::printf("\n%d rows within their bounds, %d differ, %d deliberate differences, %d skipped\nCSV: %s\n", nOk, nFail,
              nDeliberate, nSkipped, csvPath.string().c_str());
  return 0;
}
