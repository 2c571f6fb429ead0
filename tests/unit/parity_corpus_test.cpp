// Parity with the real pbrt-v3 on the rows of bench/parity_corpus.h (every
// renderable corpus scene, every refs scene, our own parity scenes): lsc
// renders the row's reduced variant, the very text pbrt-v3 rendered into
// the cache ($LSC_PARITY_CACHE, default ~/.cache/lsc-parity; filled by
// `PBRT_V3=... bench_parity --render-pbrt 1`), and its statistics must be
// within the noise-aware bounds of tests/README.md ("Parity with pbrt-v3"):
//   - every channel mean within 4 standard errors of pbrt-v3's long render R
//     (standard errors from block sums of lsc's two half-sample estimates
//     and of pbrt-v3's two independent renders A and B);
//   - relMSE against R, per pixel and of 8x8 block means, at most 4 spreads
//     above pbrt-v3's own at the same settings (the spread: the larger of
//     |relMSE_A - relMSE_B| / sqrt 2 and the statistic's standard error).
// Rows marked deliberate (lsc differs from pbrt-v3 on purpose) check the
// means against R only: pbrt-v3's own A is biased there, so its relMSE is
// no yardstick.
// By default only the rows marked quick (about a second of lsc rendering
// each, every integrator, the crop rows, our scenes) are checked, so that
// the test stays cheap where the cache is; LSC_PARITY_ALL=1 checks every
// row (bench_parity prints them all). Without ../shared or without the
// cached pbrt-v3 renders a row is skipped with a message (CI has no
// pbrt-v3); reference_images_test.cpp is the part that runs everywhere
// ../shared/refs is.
#include <doctest/doctest.h>

#include "../../bench/parity_corpus.h"

using namespace lsc;
using namespace lsc::parity;

namespace {

// Checks one row; returns false (and says why in *skipped) when skipped.
bool CheckRow(const Row &row, std::string *skipped) {
  const std::string id = row.id;  // (doctest prints a const char * as a pointer)
  CAPTURE(id);
  if (!fs::exists(ScenePath(row))) {
    *skipped = ScenePath(row).string() + " is absent";
    return false;
  }
  std::string error;
  Variant a, b, r;
  REQUIRE_MESSAGE(MakeVariant(row, Kind::A, &a, &error), error);
  REQUIRE_MESSAGE(MakeVariant(row, Kind::R, &r, &error), error);
  REQUIRE_MESSAGE(MakeVariant(row, Kind::B, &b, &error), error);
  const bool haveB = HasB(row, a);
  if (!fs::exists(CachedImage(a)) || !fs::exists(CachedImage(r)) || (haveB && !fs::exists(CachedImage(b)))) {
    *skipped = "pbrt-v3's renders are not in the cache";
    return false;
  }
  Rgb A, B, R, L, L0, L1;
  REQUIRE_MESSAGE(ReadRgb(CachedImage(a), &A, &error), error);
  REQUIRE_MESSAGE(ReadRgb(CachedImage(r), &R, &error), error);
  if (haveB) REQUIRE_MESSAGE(ReadRgb(CachedImage(b), &B, &error), error);
  if (row.refFullFrame) R = Cut(R, a.xres, a.yres, a.crop);
  double seconds = 0, scaleErr = 0;
  REQUIRE_MESSAGE(RenderLsc(a, 1, 2, &L, &L0, &L1, &seconds, &error, &scaleErr), error);
  REQUIRE(L.w == A.w);
  REQUIRE(L.h == A.h);
  REQUIRE(R.w == A.w);
  REQUIRE(R.h == A.h);
  Result x = Compare(L, L0, L1, A, haveB ? &B : nullptr, R, double(a.spp) / double(r.spp), scaleErr,
                     a.meansAgainstA);
  const double *target = a.meansAgainstA ? x.mA : x.mR;
  const bool deliberate = *row.deliberate != 0;
  MESSAGE(id << ": means lsc/" << std::string(a.meansAgainstA ? "A" : "R") << " - 1 = " << (x.mL[0] / target[0] - 1) * 100
                 << "% " << (x.mL[1] / target[1] - 1) * 100 << "% " << (x.mL[2] / target[2] - 1) * 100 << "% (z "
                 << x.zMean[0] << " " << x.zMean[1] << " " << x.zMean[2] << "), pbrt-v3 A/R - 1 = "
                 << (x.mA[1] / x.mR[1] - 1) * 100 << "% (G), relMSE lsc " << x.relL.value << " pbrt-v3 "
                 << x.relA.value << " / " << (haveB ? x.relB.value : -1) << " (z " << x.zRel << "), blocks "
                 << x.blkL.value << " / " << x.blkA.value << " (z " << x.zBlk << "), lsc " << seconds << std::string(" s")
                 << std::string(deliberate ? " [deliberate difference: means against R only]" : ""));
  CHECK(x.nonFinite == 0);
  for (int c = 0; c < 3; ++c) CHECK(std::abs(x.zMean[c]) <= kMeanZ);
  if (!deliberate) {
    CHECK(x.zRel <= kRelZ);
    CHECK(x.zBlk <= kRelZ);
  }
  return true;
}

void CheckRows(Root root) {
  if (root != Root::Repo && !fs::exists(SharedDir())) {
    MESSAGE("skipped: " << SharedDir().string() << " is absent (LSC_SHARED_DIR)");
    return;
  }
  const char *allEnv = std::getenv("LSC_PARITY_ALL");
  const bool all = allEnv && *allEnv && std::string(allEnv) != "0";
  int checked = 0, total = 0, notQuick = 0;
  std::string skippedRows;
  for (const Row &row : Rows()) {
    if (row.root != root) continue;
    ++total;
    if (!all && !row.quick) {
      ++notQuick;
      continue;
    }
    std::string why;
    if (CheckRow(row, &why)) ++checked;
    else skippedRows += std::string("\n  ") + row.id + ": " + why;
  }
  if (!skippedRows.empty())
    MESSAGE("skipped rows (fill the cache: PBRT_V3=... bench_parity --render-pbrt 1 --rows ID):" << skippedRows);
  MESSAGE(checked << " of " << total << " rows checked against pbrt-v3 in " << CacheDir().string() << ", "
                  << notQuick << " not quick (LSC_PARITY_ALL=1 checks them)");
}

}  // namespace

TEST_CASE("parity: corpus scenes against pbrt-v3" * doctest::test_suite("parity")) { CheckRows(Root::Corpus); }
TEST_CASE("parity: refs scenes against pbrt-v3" * doctest::test_suite("parity")) { CheckRows(Root::Refs); }
TEST_CASE("parity: our parity scenes against pbrt-v3" * doctest::test_suite("parity")) { CheckRows(Root::Repo); }
