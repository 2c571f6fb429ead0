// Benchmark: the LSC's optimizers on a synthetic many-light problem.
//
// 100 light groups at 640x480 (2 half-sample sets with 1 % noise): 30
// distinct coloured lights, 30 exact duplicates of them, 40 faint lights.
// Prints lights kept, metric values and optimizer time for "sparse" and for
// "ga" at the thesis's settings (15 chromosomes; 100, 500, 1000 generations).
// Targets (issue 4): sparse < 2 s, ga 15 x 1000 < 30 s.
//
//   bench_lsc_optimizers [--width W --height H --lights N --seed S --repeat R --ga 0|1]
// --repeat R: sparse runs R times (the table shows the fastest; every run
// must give the same scales, checked); --ga 0 skips the GA rows.
#include <chrono>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "../tests/unit/lsc_synthetic.h"
#include "lsc/ga_optimizer.h"
#include "lsc/group_basis.h"
#include "lsc/change_estimate.h"
#include "lsc/metrics.h"
#include "lsc/sparse_solver.h"

using namespace lsc;

// A localised light footprint (one Gaussian, sigma 4-10 % of the image) on a
// dim ambient floor, so that no other light can stand in for it.
static std::vector<float> Footprint(int W, int H, uint64_t seed, float intensity, float r, float g, float b) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  float cx = u(rng) * W, cy = u(rng) * H, sig = (0.04f + 0.06f * u(rng)) * float(std::max(W, H));
  std::vector<float> img(size_t(W) * H * 3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      float d2 = ((x - cx) * (x - cx) + (y - cy) * (y - cy)) / (2 * sig * sig);
      float v = intensity * (std::exp(-d2) + 0.02f);
      float *p = &img[(size_t(y) * W + x) * 3];
      p[0] = v * r; p[1] = v * g; p[2] = v * b;
    }
  return img;
}

int main(int argc, char **argv) {
  int W = 640, H = 480, N = 100;
  uint64_t seed = 1;
  int repeat = 3;
  bool runGa = true;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--width")) W = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--height")) H = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--lights")) N = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seed")) seed = std::strtoull(argv[i + 1], nullptr, 10);
    else if (!std::strcmp(argv[i], "--repeat")) repeat = std::max(1, std::atoi(argv[i + 1]));
    else if (!std::strcmp(argv[i], "--ga")) runGa = std::atoi(argv[i + 1]) != 0;
  }
  auto t0 = std::chrono::steady_clock::now();
  std::vector<std::vector<float>> g;
  int distinct = N * 3 / 10, faint = N - 2 * distinct;
  for (int i = 0; i < distinct; ++i)
    g.push_back(Footprint(W, H, seed * 1000 + i, 0.15f, 0.6f + 0.01f * i, 0.8f, 1.f - 0.01f * i));
  for (int i = 0; i < distinct; ++i) g.push_back(g[size_t(i)]);
  for (int i = 0; i < faint; ++i) g.push_back(lsc::testing::SmoothImage(W, H, seed * 1000 + 500 + i, 0.0004f));
  LightGroupImage img = lsc::testing::MakeLightGroupImage(W, H, g, 2, 0.01f, seed);
  g.clear();
  double setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("synthetic problem: %d lights (%d distinct, %d duplicates, %d faint) at %dx%d, 2 halves; setup %.1f s\n",
              N, distinct, distinct, faint, W, H, setup);
  std::printf("known optimum: <= %d lights\n\n", distinct);
  ScaleProblem p;
  p.buffers = &img;
  std::printf("%-22s %7s %9s %9s %9s %11s %7s %9s %8s\n", "optimizer", "lights", "meanDE", "p99DE", "relL1",
              "simpleDiff", "bounds", "wall[s]", "cpu[s]");
  std::clock_t cpu0 = std::clock();
  auto row = [&](const char *name, const ScaleSolution &s) {
    double cpu = double(std::clock() - cpu0) / CLOCKS_PER_SEC;
    std::printf("%-22s %3d/%-3d %9.4f %9.4f %9.5f %11.6f %7s %9.3f %8.3f\n", name, s.GroupsOn(), N,
                s.fullMetrics.meanDeltaE, s.fullMetrics.p99DeltaE, s.fullMetrics.relL1,
                s.fullMetrics.simpleDifference, s.withinBounds ? "ok" : "FAIL", s.seconds, cpu);
    if (!s.notes.empty()) std::printf("    %s\n", s.notes.c_str());
    std::fflush(stdout);
    cpu0 = std::clock();
  };
  {
    auto c0 = std::chrono::steady_clock::now();
    BoundsChecker checker(p);
    auto c1 = std::chrono::steady_clock::now();
    std::vector<float> ones(size_t(N), 1.f), half(size_t(N), 0.f);
    for (int i = 0; i < N / 2; ++i) half[size_t(i)] = 1.f;
    checker.Check(ones, false);
    auto c2 = std::chrono::steady_clock::now();
    checker.Check(half, false);
    auto c3 = std::chrono::steady_clock::now();
    {
      std::vector<float> t = GroupImageView(img, 1).Beauty(), c = GroupImageView(img, 1).Combine(half);
      PerceptualMetrics m(W, H, t.data());
      const int reps = 20;
      std::clock_t k0 = std::clock();
      auto w0 = std::chrono::steady_clock::now();
      double sink = 0;
      for (int i = 0; i < reps; ++i) sink += m.Evaluate(c.data()).meanDeltaE;
      double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count() / reps;
      double cpu = double(std::clock() - k0) / CLOCKS_PER_SEC / reps;
      std::printf("metrics: one %dx%d evaluation %.2f ms wall, %.2f ms cpu (mean dE %.3f)\n", W, H, 1e3 * wall,
                  1e3 * cpu, sink / reps);
      // The noise-aware evaluation (two halves' changes, 7x7 windows) and
      // one combination of half the groups, the two parts of a check.
      std::vector<float> dA = GroupImageView(img, 0).Combine(half), dB = c;
      for (size_t i = 0; i < dA.size(); ++i) {
        dA[i] -= t[i];
        dB[i] -= t[i];
      }
      ChangeEstimator est(W, H, t.data());
      ChangeEstimator::Scratch cs;
      k0 = std::clock();
      w0 = std::chrono::steady_clock::now();
      for (int i = 0; i < reps; ++i) sink += est.Estimate(dA.data(), dB.data(), 1.645, &cs).upper.meanDeltaE;
      wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count() / reps;
      cpu = double(std::clock() - k0) / CLOCKS_PER_SEC / reps;
      std::printf("metrics: one noise-aware (cross, 7x7) evaluation %.2f ms wall, %.2f ms cpu\n", 1e3 * wall, 1e3 * cpu);
      GroupImageView vB(img, 1);
      k0 = std::clock();
      w0 = std::chrono::steady_clock::now();
      for (int i = 0; i < reps; ++i) vB.Combine(half.data(), c.data());
      wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count() / reps;
      cpu = double(std::clock() - k0) / CLOCKS_PER_SEC / reps;
      std::printf("combine: %d groups of one half %.2f ms wall, %.2f ms cpu\n", N / 2, 1e3 * wall, 1e3 * cpu);
    }
    std::printf("bounds checker setup %.3f s; one check (half B + full) with %d groups %.3f s, with %d groups %.3f s\n\n",
                std::chrono::duration<double>(c1 - c0).count(), N, std::chrono::duration<double>(c2 - c1).count(),
                N / 2, std::chrono::duration<double>(c3 - c2).count());
  }
  {
    // Best of `repeat` (the machine is shared); every run must agree.
    ScaleSolution best;
    std::clock_t bestCpu = 0;
    for (int r = 0; r < repeat; ++r) {
      std::clock_t k0 = std::clock();
      ScaleSolution s = SparseScaleSolver().Solve(p);
      std::clock_t k = std::clock() - k0;
      if (r > 0 && s.scales != best.scales) {
        std::printf("sparse: run %d gave different scales than run 1 (not deterministic)\n", r + 1);
        return 1;
      }
      std::printf("sparse run %d: %.3f s wall, %.3f s cpu\n", r + 1, s.seconds, double(k) / CLOCKS_PER_SEC);
      if (r == 0 || s.seconds < best.seconds) {
        best = s;
        bestCpu = k;
      }
    }
    cpu0 = std::clock() - bestCpu;
    row(repeat > 1 ? ("sparse (best of " + std::to_string(repeat) + ")").c_str() : "sparse", best);
    std::printf("    kept group:scale");
    for (size_t g = 0; g < best.scales.size(); ++g)
      if (best.scales[g] != 0) std::printf(" %zu:%g", g, best.scales[g]);
    std::printf("\n");
  }
  if (!runGa) return 0;
  for (int gens : {100, 500, 1000}) {
    GeneticOptions o;
    o.generations = gens;
    o.seed = seed;
    std::string name = "ga float 15x" + std::to_string(gens);
    cpu0 = std::clock();
    row(name.c_str(), GeneticScaleOptimizer(o).Solve(p));
  }
  GeneticOptions ob;
  ob.mode = GeneticOptions::Mode::Binary;
  ob.seed = seed;
  cpu0 = std::clock();
  row("ga binary 15x1000", GeneticScaleOptimizer(ob).Solve(p));
  std::printf("\n(cpu = process CPU time over all threads; wall time on an idle 2-core machine is about cpu/2;\n"
              " the machine's load average while running: see `uptime`)\n");
  return 0;
}
