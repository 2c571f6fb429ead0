#include <doctest/doctest.h>

#include "lsc/ga_optimizer.h"
#include "lsc/sparse_solver.h"
#include "lsc_synthetic.h"

using namespace lsc;
using namespace lsc::testing;

namespace {
// 3 strong coloured lights + `faint` lights far below visibility.
LightGroupImage UselessLightsScene(int W, int H, int faint) {
  std::vector<std::vector<float>> g;
  g.push_back(SmoothImage(W, H, 41, 0.3f, 1.f, 0.8f, 0.6f));
  g.push_back(SmoothImage(W, H, 42, 0.3f, 0.5f, 0.7f, 1.f));
  g.push_back(SmoothImage(W, H, 43, 0.2f, 1.f, 1.f, 1.f));
  for (int i = 0; i < faint; ++i) g.push_back(SmoothImage(W, H, 100 + i, 0.0002f));
  return MakeLightGroupImage(W, H, g);
}
}  // namespace

TEST_CASE("lsc ga: binary mode removes useless lights, same seed, same result") {
  LightGroupImage img = UselessLightsScene(48, 32, 6);
  ScaleProblem p;
  p.buffers = &img;
  GeneticOptions o;
  o.mode = GeneticOptions::Mode::Binary;
  o.generations = 150;
  o.seed = 5;
  ScaleSolution a = GeneticScaleOptimizer(o).Solve(p);
  REQUIRE(a.scales.size() == 9);
  CHECK(a.GroupsOn() == 3);
  for (int i = 0; i < 3; ++i) CHECK(a.scales[size_t(i)] == 1.f);
  // The strong ones were found essential (the thesis's speed-up).
  CHECK(a.essentialGroups == std::vector<int>{0, 1, 2});
  CHECK(a.trace.size() == 150);
  CHECK(a.trace.back().lightsOn == 3);
  // Fitness of the best never gets worse (elitism).
  for (size_t i = 1; i < a.trace.size(); ++i) CHECK(a.trace[i].fitness <= a.trace[i - 1].fitness);
  ScaleSolution b = GeneticScaleOptimizer(o).Solve(p);
  CHECK(a.scales == b.scales);
  CHECK(a.trace.back().fitness == b.trace.back().fitness);

  // Float mode with random every-5th chromosomes: still deterministic.
  o.mode = GeneticOptions::Mode::Float;
  o.randomEvery5th = true;
  o.generations = 100;
  ScaleSolution c = GeneticScaleOptimizer(o).Solve(p), d = GeneticScaleOptimizer(o).Solve(p);
  CHECK(c.scales == d.scales);
  // Float mode: a duplicate is not "essential" (its twin can take over).
  std::vector<std::vector<float>> g = {SmoothImage(32, 24, 1, 0.3f)};
  g.push_back(g[0]);
  LightGroupImage dup = MakeLightGroupImage(32, 24, g);
  p.buffers = &dup;
  o.randomEvery5th = false;
  ScaleSolution e = GeneticScaleOptimizer(o).Solve(p);
  CHECK(e.essentialGroups.empty());
  o.mode = GeneticOptions::Mode::Binary;
  e = GeneticScaleOptimizer(o).Solve(p);
  CHECK(e.essentialGroups.size() == 2);
}

TEST_CASE("lsc ga vs sparse on a synthetic 30-light problem: sparse has no more lights at no larger error") {
  const int W = 64, H = 48;
  std::vector<std::vector<float>> g;
  for (int i = 0; i < 10; ++i)  // strong, distinct, coloured
    g.push_back(SmoothImage(W, H, 200 + i, 0.08f, 0.5f + 0.05f * i, 0.8f, 1.f - 0.05f * i, 2));
  for (int i = 0; i < 10; ++i) g.push_back(g[size_t(i)]);  // coincident twins
  for (int i = 0; i < 10; ++i) g.push_back(SmoothImage(W, H, 300 + i, 0.001f));  // faint
  LightGroupImage img = MakeLightGroupImage(W, H, g);
  ScaleProblem p;
  p.buffers = &img;
  GeneticOptions o;  // thesis settings: float mode, 15 chromosomes
  o.generations = 500;
  o.seed = 3;
  ScaleSolution ga = GeneticScaleOptimizer(o).Solve(p);
  MESSAGE("ga keeps " << ga.GroupsOn() << " of 30, simple difference " << ga.fullMetrics.simpleDifference);
  // Sparse under the GA's own error measure at the GA's achieved error.
  ScaleProblem q = p;
  q.bounds.useMeanDeltaE = q.bounds.useP99DeltaE = q.bounds.useRelL1 = false;
  q.bounds.useSimpleDifference = true;
  q.bounds.maxSimpleDifference = float(std::max(ga.fullMetrics.simpleDifference, 1e-6));
  ScaleSolution sp = SparseScaleSolver().Solve(q);
  MESSAGE("sparse keeps " << sp.GroupsOn() << ", simple difference " << sp.fullMetrics.simpleDifference);
  CHECK(sp.withinBounds);
  CHECK(sp.GroupsOn() <= ga.GroupsOn());
  CHECK(sp.fullMetrics.simpleDifference <= q.bounds.maxSimpleDifference);
  // And with the default perceptual bounds at most one of each twin pair is needed.
  ScaleSolution sd = SparseScaleSolver().Solve(p);
  CHECK(sd.withinBounds);
  CHECK(sd.GroupsOn() <= 10);
}
