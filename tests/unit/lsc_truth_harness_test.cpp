// The truth harness itself (tests/lsc_truth/truth_harness.h): its exact
// optimum on synthetic ground truths whose optimum is known, the ground-truth
// noise of an answer, and how a run's outcome is read from what lsc-pbrt
// leaves behind (a stand-in lsc-pbrt script plays each outcome).
#include <doctest/doctest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include "file_test_util.h"
#include "lsc/metrics.h"
#include "mini_json.h"
#include "truth_harness.h"

using namespace lsc;
using namespace lsc::truth;

namespace {

constexpr int kW = 16, kH = 12;

// Smooth, distinct images: a horizontal ramp, a vertical ramp, a blob.
std::vector<float> Pattern(int kind, float gain) {
  std::vector<float> img(size_t(kW) * kH * 3);
  for (int y = 0; y < kH; ++y)
    for (int x = 0; x < kW; ++x) {
      float v = kind == 0 ? 0.05f + 0.4f * float(x) / kW
              : kind == 1 ? 0.05f + 0.4f * float(y) / kH
                          : 0.3f * std::exp(-0.1f * float((x - 8) * (x - 8) + (y - 6) * (y - 6)));
      float *p = &img[3 * (size_t(y) * kW + size_t(x))];
      p[0] = gain * v;
      p[1] = gain * v * (kind == 1 ? 0.5f : 1.f);
      p[2] = gain * v * (kind == 2 ? 0.2f : 0.8f);
    }
  return img;
}

// A noise-free ground truth (both halves equal to the merged image), one light per group.
GroundTruth Synthetic(const std::vector<std::vector<float>> &groups) {
  GroundTruth gt;
  gt.width = kW;
  gt.height = kH;
  gt.numLights = int(groups.size());
  gt.group = gt.groupA = gt.groupB = groups;
  gt.target.assign(groups[0].size(), 0.f);
  for (size_t g = 0; g < groups.size(); ++g) {
    gt.lightGroup.push_back(int(g));
    gt.groupLights.push_back({int(g)});
    std::string name = "g";  // appended, not "g" + ...: g++ 12 -O3 warns falsely on that (GCC bug 105329)
    name += std::to_string(g);
    gt.groupNames.push_back(name);
    for (size_t i = 0; i < groups[g].size(); ++i) gt.target[i] += groups[g][i];
  }
  return gt;
}

}  // namespace

TEST_CASE("truth harness: exact optimum of twins, a dark light and a negligible one") {
  // 0 and 1 identical (twins), 2 different, 3 black (enclosed), 4 negligible.
  std::vector<float> zero(size_t(kW) * kH * 3, 0.f);
  GroundTruth gt = Synthetic({Pattern(0, 1), Pattern(0, 1), Pattern(1, 1), zero, Pattern(2, 0.001f)});
  Optimum o = FindOptimum(gt, TruthBounds{});
  CHECK(o.fewest == 2);
  REQUIRE(o.scales.size() == 5);
  CHECK(o.scales[0] + o.scales[1] == doctest::Approx(2).epsilon(0.02));  // one twin at 2
  CHECK((o.scales[0] == 0) != (o.scales[1] == 0));
  CHECK(o.scales[2] == doctest::Approx(1).epsilon(0.02));
  CHECK(o.scales[3] == 0);
  CHECK(o.scales[4] == 0);
  CHECK(o.feasibleAtFewest == 2);  // either twin
  CHECK(TruthBounds{}.Within(o.metrics));
}

TEST_CASE("truth harness: the optimum needs every light whose removal breaks a bound") {
  // Three distinct lights of similar size: no scale of two of them makes up for the third.
  GroundTruth gt = Synthetic({Pattern(0, 1), Pattern(1, 1), Pattern(2, 1)});
  Optimum o = FindOptimum(gt, TruthBounds{});
  CHECK(o.fewest == 3);
  // Loose bounds let one go (the blob is the smallest contribution).
  TruthBounds loose;
  loose.maxMeanDeltaE = 100;
  loose.maxP99DeltaE = 100;
  loose.maxRelL1 = 0.6;
  CHECK(FindOptimum(gt, loose).fewest < 3);
}

TEST_CASE("truth harness: an answer's ground-truth noise is the metric of (D_A - D_B) / 2") {
  GroundTruth gt = Synthetic({Pattern(0, 1), Pattern(1, 1)});
  // Half A = g1 + e, half B = g1 - e: removing light 1 has noise -e in its change.
  std::vector<float> e(gt.group[1].size());
  for (size_t i = 0; i < e.size(); ++i) e[i] = 0.02f * float((i * 7919) % 13) / 13.f;
  for (size_t i = 0; i < e.size(); ++i) {
    gt.groupA[1][i] = gt.group[1][i] + e[i];
    gt.groupB[1][i] = gt.group[1][i] - e[i];
  }
  TrueEvaluation ev = EvaluateAnswer(gt, {1.0, 0.0}, 1.f);
  std::vector<float> noisy = gt.target;
  for (size_t i = 0; i < e.size(); ++i) noisy[i] -= e[i];
  MetricValues expected = EvaluateImages(kW, kH, gt.target.data(), noisy.data());
  CHECK(ev.noise.meanDeltaE == doctest::Approx(expected.meanDeltaE).epsilon(1e-5));
  CHECK(ev.noise.relL1 == doctest::Approx(expected.relL1).epsilon(1e-5));
  CHECK(ev.noise.meanDeltaE > 0);
  // The truth is the merged change: exactly light 1's image.
  MetricValues truth = EvaluateImages(kW, kH, gt.target.data(), gt.group[0].data());
  CHECK(ev.truth.meanDeltaE == doctest::Approx(truth.meanDeltaE).epsilon(1e-5));
  // An answer that changes nothing has no noise at all.
  TrueEvaluation same = EvaluateAnswer(gt, {1.0, 1.0}, 1.f);
  CHECK(same.truth.meanDeltaE == 0);
  CHECK(same.noise.meanDeltaE == 0);
}

TEST_CASE("truth harness: a broken bound within the noise is uncertain, beyond it is not") {
  TruthBounds b;
  MetricValues m, n;
  m.meanDeltaE = 1.1;  // breaks 1.0
  n.meanDeltaE = 0.2;
  CHECK(b.BrokenOnlyWithinNoise(m, n));
  n.meanDeltaE = 0.05;
  CHECK_FALSE(b.BrokenOnlyWithinNoise(m, n));
  m.meanDeltaE = 0.9;  // holds: not "broken"
  CHECK_FALSE(b.BrokenOnlyWithinNoise(m, n));
  m.relL1 = 0.05;  // relL1 broken far beyond its noise, mean fine
  n.relL1 = 0.001;
  CHECK_FALSE(b.BrokenOnlyWithinNoise(m, n));
  CHECK(b.Ratio(m) == doctest::Approx(2.5));
}

TEST_CASE("truth harness: mini JSON reader") {
  JsonValue v = ParseJson(R"({"a": [1, 2.5e-1, {"b": "x\"y"}], "c": {"d": true, "e": null}})");
  REQUIRE(v.Find("a"));
  CHECK(v.Find("a")->array.size() == 3);
  CHECK(v.Find("a")->array[1].number == doctest::Approx(0.25));
  CHECK(v.Find("a")->array[2].Find("b")->string == "x\"y");
  CHECK(v.Path("c.d")->boolean);
  CHECK(v.Path("c.e")->IsNull());
  CHECK(v.Path("c.f") == nullptr);
  CHECK_THROWS(ParseJson("{\"a\": }"));
  CHECK_THROWS(ParseJson("[1, 2"));
}

TEST_CASE("truth harness: what the user ends up with, read from a run's exit code and files") {
  test::ScopedTempDir dir("lsc_truth_harness");
  // A stand-in for lsc-pbrt: the seed picks the outcome.
  const std::string light = R"(LightSource "point" "rgb I" [ 1 1 1 ])";  // inside printf '...'

  const std::string keepOne =
      R"({"lights": [{"id": 0, "kept": true, "scale": 2}, {"id": 1, "kept": false, "scale": 0}], )"
      R"("metrics": {"check": {"meanDeltaE": 0.5, "p99DeltaE": 1.5, "relL1": 0.01}}})";
  const std::string fake = dir / "fake-lsc-pbrt";
  {
    std::ofstream f(fake);
    f << "#!/bin/sh\n"
         "while [ $# -gt 0 ]; do case \"$1\" in --seed) seed=$2; shift;; --lsc-out) out=$2; shift;; esac; shift; done\n"
         "json=\"${out%.pbrt}.json\"\n"
         "case $seed in\n"
         "1) printf 'WorldBegin\\n" << light << "\\nWorldEnd\\n' > \"$out\"; echo '" << keepOne << "' > \"$json\"; exit 0;;\n"
         "2) echo 'nothing worth it'; exit 0;;\n"
         "3) printf 'WorldBegin\\n" << light << "\\nWorldEnd\\n' > \"$out\"; echo '" << keepOne << "' > \"$json\";\n"
         "   echo 'lsc-pbrt: error: verification failed: too far' >&2; exit 1;;\n"
         "4) echo 'lsc-pbrt: error: something broke' >&2; exit 1;;\n"
         "5) printf 'WorldBegin\\n" << light << "\\n" << light << "\\nWorldEnd\\n' > \"$out\"; echo '" << keepOne
      << "' > \"$json\"; exit 0;;\n"
         "6) echo 'lsc-pbrt: error: unknown lsc setting '\\''objective'\\''' >&2; exit 1;;\n"
         "esac\n";
  }
  std::filesystem::permissions(fake, std::filesystem::perms::owner_all);
  const std::string scene = dir / "scene.pbrt";
  { std::ofstream(scene) << "WorldBegin\nWorldEnd\n"; }
  // Two identical lights: keeping one at 2 is exact.
  GroundTruth gt = Synthetic({Pattern(0, 1), Pattern(0, 1)});
  auto run = [&](uint64_t seed) {
    LscRunOptions o;
    o.exe = fake;
    o.workDir = dir.path / ("seed" + std::to_string(seed));
    return RunLsc(scene, seed, o, gt, TruthBounds{});
  };

  LscRun a = run(1);
  INFO(a.message);
  CHECK(a.kind == LscRun::Kind::Answer);
  CHECK(a.keptLights == 1);
  CHECK(a.groupScales == std::vector<double>{2.0, 0.0});
  CHECK(a.holds);
  CHECK(a.eval.truth.meanDeltaE == 0);
  REQUIRE(a.haveEstimate);
  CHECK(a.estimate.p99DeltaE == doctest::Approx(1.5));

  LscRun o = run(2);
  CHECK(o.kind == LscRun::Kind::Original);
  CHECK(o.keptLights == 2);
  CHECK(o.holds);

  LscRun r = run(3);
  CHECK(r.kind == LscRun::Kind::Rejected);
  CHECK(r.exitCode == 1);
  CHECK(r.groupScales == std::vector<double>{1.0, 1.0});  // the user keeps the original
  CHECK(r.holds);
  CHECK(r.haveRejectedAnswer);
  CHECK(r.rejectedKept == 1);
  CHECK(r.rejectedWouldHold);  // a false rejection
  CHECK(r.leftUnderOutputName);

  LscRun e = run(4);
  CHECK(e.kind == LscRun::Kind::Error);
  CHECK_FALSE(e.holds);
  CHECK(e.message.find("something broke") != std::string::npos);

  LscRun m = run(5);  // out.pbrt holds 2 lights, the report keeps 1
  INFO(m.message);
  CHECK(m.kind == LscRun::Kind::Error);
  CHECK(m.message.find("has 2 lights") != std::string::npos);

  LscRun u = run(6);
  CHECK(u.kind == LscRun::Kind::Error);
  CHECK(u.message.find("unknown lsc setting") != std::string::npos);
}
