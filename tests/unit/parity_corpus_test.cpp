// Parity with the real pbrt-v3 on every row of bench/parity_corpus.h (every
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
//     |relMSE_A - relMSE_B| / sqrt 2 and the block standard errors).
// Rows whose pbrt-v3 renders are not in the cache are skipped with a
// message (CI has no pbrt-v3); reference_images_test.cpp is the part that
// runs everywhere ../shared/refs is.
#include <doctest/doctest.h>

#include "../../bench/parity_corpus.h"

using namespace lsc;
using namespace lsc::parity;

namespace {

// Checks one row; returns false when it was skipped.
bool CheckRow(const Row &row) {
  CAPTURE(row.id);
  if (!fs::exists(ScenePath(row))) {
    MESSAGE(row.id << ": skipped, " << ScenePath(row).string() << " is absent");
    return false;
  }
  std::string error;
  Variant a, b, r;
  REQUIRE_MESSAGE(MakeVariant(row, Kind::A, &a, &error), error);
  REQUIRE_MESSAGE(MakeVariant(row, Kind::R, &r, &error), error);
  REQUIRE_MESSAGE(MakeVariant(row, Kind::B, &b, &error), error);
  const bool haveB = HasB(row, a);
  if (!fs::exists(CachedImage(a)) || !fs::exists(CachedImage(r)) || (haveB && !fs::exists(CachedImage(b)))) {
    MESSAGE(row.id << ": skipped, pbrt-v3's renders are not in " << CacheDir().string()
                   << " (PBRT_V3=... bench_parity --render-pbrt 1 --rows " << row.id << ")");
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
  MESSAGE(row.id << ": means lsc/" << (a.meansAgainstA ? "A" : "R") << " - 1 = " << (x.mL[0] / target[0] - 1) * 100
                 << "% " << (x.mL[1] / target[1] - 1) * 100 << "% " << (x.mL[2] / target[2] - 1) * 100 << "% (z " << x.zMean[0] << " " << x.zMean[1] << " "
                 << x.zMean[2] << "), relMSE lsc " << x.relL.value << " pbrt-v3 " << x.relA.value << " / "
                 << (haveB ? x.relB.value : -1) << " (z " << x.zRel << "), blocks " << x.blkL.value << " / "
                 << x.blkA.value << " (z " << x.zBlk << ")" << (*row.deliberate ? " [deliberate difference]" : ""));
  CHECK(x.nonFinite == 0);
  for (int c = 0; c < 3; ++c) CHECK(std::abs(x.zMean[c]) <= kMeanZ);
  CHECK(x.zRel <= kRelZ);
  CHECK(x.zBlk <= kRelZ);
  return true;
}

void CheckRows(Root root) {
  if (root != Root::Repo && !fs::exists(SharedDir())) {
    MESSAGE("skipped: " << SharedDir().string() << " is absent");
    return;
  }
  int checked = 0, total = 0;
  for (const Row &row : Rows())
    if (row.root == root) {
      ++total;
      checked += CheckRow(row) ? 1 : 0;
    }
  MESSAGE(checked << " of " << total << " rows checked against pbrt-v3 (the others skipped)");
}

}  // namespace

TEST_CASE("parity: corpus scenes against pbrt-v3" * doctest::test_suite("parity")) { CheckRows(Root::Corpus); }
TEST_CASE("parity: refs scenes against pbrt-v3" * doctest::test_suite("parity")) { CheckRows(Root::Refs); }
TEST_CASE("parity: our parity scenes against pbrt-v3" * doctest::test_suite("parity")) { CheckRows(Root::Repo); }
