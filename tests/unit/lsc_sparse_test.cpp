#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>

#include "lsc/sparse_solver.h"
#include "lsc_synthetic.h"

using namespace lsc;
using namespace lsc::testing;

namespace {
ScaleProblem Problem(const LightGroupImage &img) {
  ScaleProblem p;
  p.buffers = &img;
  return p;
}
}  // namespace

TEST_CASE("lsc sparse: coincident duplicates and zero lights give the exact optimum") {
  const int W = 64, H = 48;
  std::vector<std::vector<float>> g;
  g.push_back(SmoothImage(W, H, 1, 0.20f));                 // 0: A
  g.push_back(g[0]);                                        // 1: duplicate of A
  g.push_back(SmoothImage(W, H, 2, 0.15f, 1.f, 0.6f, 0.3f)); // 2: orange B
  g.push_back(std::vector<float>(size_t(W) * H * 3, 0.f));  // 3: contributes nothing
  g.push_back(SmoothImage(W, H, 3, 0.15f, 0.3f, 0.5f, 1.f)); // 4: blue C
  g.push_back(std::vector<float>(size_t(W) * H * 3, 0.f));  // 5: nothing
  LightGroupImage img = MakeLightGroupImage(W, H, g);
  ScaleProblem p = Problem(img);
  ScaleSolution s = SparseScaleSolver().Solve(p);
  REQUIRE(s.scales.size() == 6);
  CHECK(s.withinBounds);
  CHECK(s.GroupsOn() == 3);
  // Exactly one of the pair, at scale 2; the others untouched.
  CHECK(((s.scales[0] == 2.f && s.scales[1] == 0.f) || (s.scales[0] == 0.f && s.scales[1] == 2.f)));
  CHECK(s.scales[2] == 1.f);
  CHECK(s.scales[4] == 1.f);
  CHECK(s.scales[3] == 0.f);
  CHECK(s.scales[5] == 0.f);
  CHECK(s.checkMetrics.meanDeltaE < 1e-3);
  // Deterministic.
  ScaleSolution s2 = SparseScaleSolver().Solve(p);
  CHECK(s2.scales == s.scales);
}

TEST_CASE("lsc sparse: only zero lights removed, the rest keep exactly 1") {
  const int W = 40, H = 30;
  std::vector<std::vector<float>> g;
  for (int i = 0; i < 5; ++i) g.push_back(SmoothImage(W, H, 10 + i, 0.2f, 1.f, 0.5f + 0.1f * i, 0.2f));
  g.insert(g.begin() + 2, std::vector<float>(size_t(W) * H * 3, 0.f));
  LightGroupImage img = MakeLightGroupImage(W, H, g);
  ScaleSolution s = SparseScaleSolver().Solve(Problem(img));
  CHECK(s.withinBounds);
  CHECK(s.scales[2] == 0.f);
  for (int i : {0, 1, 3, 4, 5}) CHECK(s.scales[size_t(i)] == 1.f);
}

TEST_CASE("lsc sparse: faint lights removed, fixed groups untouched, trivial cases") {
  const int W = 40, H = 30;
  std::vector<std::vector<float>> g;
  g.push_back(SmoothImage(W, H, 21, 0.3f));
  g.push_back(SmoothImage(W, H, 22, 0.3f, 0.4f, 0.8f, 1.f));
  g.push_back(SmoothImage(W, H, 23, 0.0005f));  // far below a JND
  g.push_back(SmoothImage(W, H, 24, 0.0005f));
  LightGroupImage img = MakeLightGroupImage(W, H, g);
  ScaleProblem p = Problem(img);
  ScaleSolution s = SparseScaleSolver().Solve(p);
  CHECK(s.withinBounds);
  CHECK(s.scales[2] == 0.f);
  CHECK(s.scales[3] == 0.f);
  CHECK(s.scales[0] > 0.f);
  CHECK(s.scales[1] > 0.f);
  // A fixed faint group stays at 1.
  p.fixedGroups = {false, false, true, false};
  s = SparseScaleSolver().Solve(p);
  CHECK(s.scales[2] == 1.f);
  CHECK(s.scales[3] == 0.f);
  // All fixed: trivial answer.
  p.fixedGroups = {true, true, true, true};
  s = SparseScaleSolver().Solve(p);
  CHECK(s.scales == std::vector<float>{1, 1, 1, 1});
  CHECK(s.withinBounds);
  // One light, essential.
  LightGroupImage one = MakeLightGroupImage(W, H, {SmoothImage(W, H, 5, 0.3f)});
  s = SparseScaleSolver().Solve(Problem(one));
  CHECK(s.scales == std::vector<float>{1});
  CHECK(s.withinBounds);
  // No groups at all.
  LightGroupImage none(W, H, {}, 1);
  none.SetUnitWeights(0);
  s = SparseScaleSolver().Solve(Problem(none));
  CHECK(s.scales.empty());
}

TEST_CASE("lsc sparse: two noisy halves, fit on A and check on B") {
  const int W = 48, H = 32;
  std::vector<std::vector<float>> g;
  g.push_back(SmoothImage(W, H, 31, 0.25f));
  g.push_back(g[0]);
  g.push_back(SmoothImage(W, H, 32, 0.25f, 1.f, 0.7f, 0.5f));
  g.push_back(SmoothImage(W, H, 33, 0.0003f));
  LightGroupImage img = MakeLightGroupImage(W, H, g, 2, 0.01f);
  ScaleSolution s = SparseScaleSolver().Solve(Problem(img));
  CHECK(s.withinBounds);
  CHECK(s.GroupsOn() == 2);
  CHECK(s.scales[2] > 0.95f);
  CHECK(s.scales[3] == 0.f);
  CHECK(s.scales[0] + s.scales[1] == doctest::Approx(2).epsilon(0.02));
}

TEST_CASE("lsc sparse: the noise-aware check merges noisy twins but keeps a real faint light") {
  const int W = 64, H = 48;
  std::vector<std::vector<float>> g;
  g.push_back(SmoothImage(W, H, 51, 0.25f));
  g.push_back(g[0]);                                          // coincident twin
  g.push_back(SmoothImage(W, H, 52, 0.25f, 0.5f, 0.7f, 1.f));
  // Small but visible: a spot (sigma 8 px) doubling the light locally, which
  // no other light can stand in for.
  std::vector<float> spot(size_t(W) * H * 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      float v = 0.4f * std::exp(-((x - 20) * (x - 20) + (y - 30) * (y - 30)) / 128.f);
      for (int c = 0; c < 3; ++c) spot[(size_t(y) * W + x) * 3 + c] = v;
    }
  g.push_back(spot);
  // Per-sample noise, independent per group and half (multiplicative, 2 %):
  // the twins' difference is then below a third of the p99 bound per pixel,
  // what a per-pixel p99 needs to tell it from a change (change_estimate.h).
  const float kNoise = 0.02f;
  LightGroupImage img = MakeLightGroupImage(W, H, g, 2, kNoise, 11);
  ScaleProblem p;
  p.buffers = &img;
  {
    BoundsChecker ck(p);
    {
      const std::vector<float> a = GroupImageView(img, 0).Beauty(), b = GroupImageView(img, 1).Beauty();
      MESSAGE("halves differ by " << FormatMetrics(EvaluateImages(W, H, a.data(), b.data()), p.bounds));
    }
    BoundsChecker::Result r = ck.Check({2, 0, 1, 1}, false);
    MESSAGE("twin merge: noise-aware mean dE " << r.check.meanDeltaE << " p99 " << r.check.p99DeltaE << " relL1 "
            << r.check.relL1 << "; plain " << r.full.meanDeltaE << " / " << r.full.p99DeltaE << " / " << r.full.relL1);
    CHECK(r.check.Within(p.bounds));
    r = ck.Check({1, 1, 1, 0}, false);
    CHECK_FALSE(r.check.Within(p.bounds));
    MESSAGE("spot removed: noise-aware mean dE " << r.check.meanDeltaE << " p99 " << r.check.p99DeltaE << " relL1 "
            << r.check.relL1 << "; plain " << r.full.meanDeltaE << " / " << r.full.p99DeltaE << " / " << r.full.relL1);
  }
  ScaleSolution s = SparseScaleSolver().Solve(p);
  CHECK(s.withinBounds);
  CHECK(s.GroupsOn() == 3);
  CHECK(((s.scales[0] == 0.f) != (s.scales[1] == 0.f)));
  // Snapped to the simplest scales: the twin at exactly 2, the rest untouched.
  CHECK(s.scales[0] + s.scales[1] == 2.f);
  CHECK(s.scales[2] == 1.f);
  CHECK(s.scales[3] == 1.f);
  // With noise 3x as strong, the twins' difference cannot be told from a
  // thin change any more: the twins stay.
  LightGroupImage noisy = MakeLightGroupImage(W, H, g, 2, 3 * kNoise, 11);
  ScaleProblem q;
  q.buffers = &noisy;
  ScaleSolution kept = SparseScaleSolver().Solve(q);
  MESSAGE("at 3x the noise the search keeps " << kept.GroupsOn() << " groups");
  CHECK(kept.GroupsOn() == 4);
}

TEST_CASE("lsc bounds checker: a candidate built from the previous one matches a fresh check") {
  // The checker combines a candidate from the last one when they differ in
  // few groups (a greedy step); the metrics must be those of a fresh
  // combination, with two halves (noise-aware) and with one (plain).
  const int W = 48, H = 40;
  std::vector<std::vector<float>> g;
  for (int i = 0; i < 6; ++i) g.push_back(SmoothImage(W, H, 60 + i, 0.15f, 1.f, 0.6f + 0.05f * i, 0.4f));
  for (int halves : {2, 1}) {
    LightGroupImage img = MakeLightGroupImage(W, H, g, halves, 0.03f, 5);
    ScaleProblem p;
    p.buffers = &img;
    const std::vector<std::vector<float>> seq = {
        {1.3f, 0.7f, 0, 1, 1.2f, 0}, {1.3f, 0.7f, 0, 1, 1.5f, 0}, {1.3f, 0, 0, 1, 1.5f, 0}, {1, 1, 1, 1, 1, 1},
        {1, 1, 1, 0, 1, 1}, {1.3f, 0, 0, 1, 1.5f, 0}};
    BoundsChecker chained(p);
    for (const std::vector<float> &s : seq) {
      BoundsChecker::Result a = chained.Check(s, false), b = BoundsChecker(p).Check(s, false);
      CHECK(a.within == b.within);
      CHECK(a.check.meanDeltaE == doctest::Approx(b.check.meanDeltaE).epsilon(1e-5));
      CHECK(a.check.p99DeltaE == doctest::Approx(b.check.p99DeltaE).epsilon(1e-3));
      CHECK(a.check.relL1 == doctest::Approx(b.check.relL1).epsilon(1e-5));
      CHECK(a.full.meanDeltaE == doctest::Approx(b.full.meanDeltaE).epsilon(1e-5));
      CHECK(a.full.relL1 == doctest::Approx(b.full.relL1).epsilon(1e-5));
    }
  }
}

// Issue 4 (corridor_extra, watch_extra): a light whose removal only its
// partners' scales must take over, with the rest untouched. C lights the
// whole image; A (reddish) and B (white) light the same patch R (10 % of the
// pixels); D (red) lights R and a small region S (1.6 %). Removing A with a
// full NNLS refit of B, C and D changes the background C as well (every
// pixel) and fails the bounds, so the elimination keeps all four. Raising
// only B (and D for R's colour), C left at 1, stays within them.
TEST_CASE("lsc sparse: a removal that only its partners take over (local refit)") {
  const int W = 64, H = 48;
  const size_t N = size_t(W) * H * 3;
  auto rect = [&](int x0, int y0, int x1, int y1, float r, float g, float b) {
    std::vector<float> v(N, 0.f);
    for (int y = y0; y < y1; ++y)
      for (int x = x0; x < x1; ++x) {
        float *p = &v[(size_t(y) * W + x) * 3];
        p[0] = r, p[1] = g, p[2] = b;
      }
    return v;
  };
  auto add = [](std::vector<float> a, const std::vector<float> &b) {
    for (size_t i = 0; i < a.size(); ++i) a[i] += b[i];
    return a;
  };
  std::vector<std::vector<float>> g;
  g.push_back(rect(0, 0, W, H, 0.2f, 0.2f, 0.2f));              // 0: C, background
  g.push_back(rect(10, 10, 30, 26, 0.2f, 0.15f, 0.15f));         // 1: A, reddish on R (320 px)
  g.push_back(rect(10, 10, 30, 26, 0.2f, 0.2f, 0.2f));           // 2: B, white on R
  g.push_back(add(rect(10, 10, 30, 26, 0.1f, 0.01f, 0.01f),      // 3: D, red on R ...
                  rect(40, 20, 48, 26, 0.07f, 0.007f, 0.007f)));  //    ... and on S (48 px)
  LightGroupImage img = MakeLightGroupImage(W, H, g);
  ScaleProblem p = Problem(img);
  SparseSolverOptions noLocal;
  noLocal.localRemovalChecks = 0;
  noLocal.localSearchChecks = 0;
  ScaleSolution without = SparseScaleSolver(noLocal).Solve(p);
  ScaleSolution with = SparseScaleSolver().Solve(p);
  MESSAGE("without local refits: " << without.GroupsOn() << " groups; with: " << with.GroupsOn() << " groups, mean dE "
                                   << with.checkMetrics.meanDeltaE << " p99 " << with.checkMetrics.p99DeltaE
                                   << " relL1 " << with.checkMetrics.relL1 << "; " << with.notes);
  CHECK(without.withinBounds);
  CHECK(without.GroupsOn() == 4);
  REQUIRE(with.withinBounds);
  CHECK(with.GroupsOn() == 3);
  CHECK(with.scales[0] == 1.f);  // the background keeps its statement
  CHECK(with.scales[1] == 0.f);  // A removed ...
  CHECK(with.scales[2] > 1.f);   // ... B takes over
  // Deterministic.
  CHECK(SparseScaleSolver().Solve(p).scales == with.scales);
}
