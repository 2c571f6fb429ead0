#include <doctest/doctest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "lsc/light_source_cleaner.h"
#include "lsc/report.h"
#include "lsc_synthetic.h"
#include "parser/parser.h"
#include "scene/light_groups.h"

using namespace lsc;
namespace fs = std::filesystem;

namespace {

std::string ReadText(const fs::path &p) {
  std::ifstream is(p, std::ios::binary);
  std::stringstream ss;
  ss << is.rdbuf();
  return ss.str();
}

// A toy "renderer" that really reads the scene: every light's image is a
// footprint chosen by its position ("point from" x, or 9 for area lights)
// times its intensity (I or L, times "scale"). Linear in the lights like the
// real one, so rewritten scenes render as the optimizer predicted.
// Its noise falls as 1 / sqrt(spp) like a renderer's (16 spp when 0), and
// its cost is 0.01 s per light per 16 spp.
LscRender FakeRender(const SceneDescription &s, const std::vector<float> &scale, uint64_t seed, int halves = 2,
                     int spp = 0, bool ignoreScaleParam = false) {
  if (spp <= 0) spp = 16;
  const int W = 48, H = 32;
  std::vector<LightGroup> groups = BuildLightGroups(s);
  std::vector<int> groupOf = LightGroupIndexOfLights(groups, s.lights.size());
  std::vector<std::vector<float>> imgs(groups.size(), std::vector<float>(size_t(W) * H * 3, 0.f));
  for (size_t i = 0; i < s.lights.size(); ++i) {
    const LightEntity &l = s.lights[i];
    const Param *I = l.params.FindSpectrum(l.isArea ? "L" : "I");
    const Param *sc = ignoreScaleParam ? nullptr : l.params.FindSpectrum("scale");
    double key = l.isArea ? 9 : l.params.GetPoint3("from", Vec3f{0, 0, 0}).x;
    std::vector<float> fp = lsc::testing::SmoothImage(W, H, uint64_t(100 + key * 10), 0.1f);
    double k = scale.empty() ? 1.0 : scale[i];
    for (size_t p = 0; p < fp.size(); ++p) {
      double v = fp[p] * k * (I ? I->numbers[p % 3] : 1.0) * (sc ? sc->numbers[p % 3] : 1.0);
      imgs[size_t(groupOf[i])][p] += float(v);
    }
  }
  LscRender r;
  r.image = lsc::testing::MakeLightGroupImage(W, H, imgs, halves, 0.02f / std::sqrt(float(spp) / 16), seed);
  r.image.samplesPerPixel = spp;
  for (size_t g = 0; g < groups.size(); ++g) r.image.MutableGroups()[g] = groups[g];
  int on = 0;
  for (size_t i = 0; i < s.lights.size(); ++i) on += scale.empty() || scale[i] != 0;
  r.cpuSeconds = r.wallSeconds = 0.01 * double(on) * spp / 16;
  return r;
}
LscRender FakeRender(const LscRenderRequest &req) {
  return FakeRender(*req.scene, req.lightScales, req.seed, 2, req.spp);
}

const char *kScene =
    "LookAt 0 0 5 0 0 0 0 1 0\nCamera \"perspective\"\nWorldBegin\n"
    "LightSource \"point\" \"point from\" [1 0 0] \"rgb I\" [1 0.8 0.6]  # A\n"
    "LightSource \"point\" \"point from\" [1 0 0] \"rgb I\" [1 0.8 0.6]  # A again\n"
    "LightSource \"point\" \"point from\" [2 0 0] \"rgb I\" [0 0 0]      # dark\n"
    "AttributeBegin\n  AreaLightSource \"diffuse\" \"rgb L\" [0.3 0.5 1]\n  Shape \"sphere\"\nAttributeEnd\n"
    "WorldEnd\n";

// Fireflies, as a few paths that find a small bright light make them: one
// pixel in 300 per half (chosen by an xorshift stream from `state`) gets 40
// times the image's brightness in the first group.
void AddFireflies(LightGroupImage *img, uint64_t state) {
  for (int h = 0; h < img->NumHalves(); ++h)
    for (int p = 0; p < img->NumPixels(); ++p) {
      state ^= state << 13, state ^= state >> 7, state ^= state << 17;
      if (state % 300 == 0)
        for (int c = 0; c < 3; ++c) img->Sum(h, 0)[3 * size_t(p) + size_t(c)] += 40.f * img->Weight(h)[p];
    }
}

fs::path TempDir(const std::string &tag) {
  fs::path d = fs::temp_directory_path() / ("lsc_cleaner_" + tag + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST_CASE("lsc cleaner: end to end on a parsed scene with a toy renderer") {
  fs::path dir = TempDir("e2e");
  { std::ofstream(dir / "scene.pbrt") << kScene; }
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  REQUIRE(scene->lights.size() == 4);
  LscRender first = FakeRender(*scene, {}, 1);
  LscOptions o;
  LscRenderer cb = [](const LscRenderRequest &req) { return FakeRender(req); };
  LscResult r = LightSourceCleaner(o).Run(*scene, first.image, cb);
  MESSAGE("toy scene: " << r.lightsAfter << " lights; " << r.choiceReason << "; " << r.stopReason);
  for (const LscCandidate &c : r.candidates)
    MESSAGE("  candidate " << c.lights << " lights, confirmed " << c.confirmed << ", upper "
                           << FormatMetrics(c.change.upper, o.bounds) << ", predicted " << c.predictedSpeedup << " ["
                           << c.predictedSpeedupLow << ", " << c.predictedSpeedupHigh << "]");
  // The time objective: the confirmed answer with the best lower confidence
  // bound of its predicted equal-quality speed-up, measured after.
  CHECK(r.withinBounds);
  CHECK(r.lightsBefore == 4);
  CHECK(r.reduced);
  CHECK(r.lightScales[2] == 0.f);  // the dark light goes in every confirmed answer
  CHECK(r.Chosen().piloted);
  for (const LscCandidate &c : r.candidates)
    if (c.confirmed && c.piloted) CHECK(c.predictedSpeedupLow <= r.Chosen().predictedSpeedupLow);
  CHECK(r.Chosen().predictedSpeedupLow > 1);
  // Smooth noise: the first three pilot seeds pin the prediction within +-25 %.
  CHECK(r.Chosen().pilotSeeds == 3);
  CHECK(r.Chosen().predictedSpeedupHigh <= 1.25 * r.Chosen().predictedSpeedup);
  CHECK(r.measuredSpeedup > 1);
  CHECK(r.verified);
  CHECK(r.verifyPassed);
  CHECK(r.verifySeeds == 3);  // precise with the first three seeds of each

  // The lights objective: the fewest lights, the twin doubled.
  o.objective = LscObjective::Lights;
  r = LightSourceCleaner(o).Run(*scene, first.image, cb);
  MESSAGE("toy scene, lights objective: " << r.lightsAfter << " lights; " << r.choiceReason);
  CHECK(r.withinBounds);
  CHECK(r.lightsAfter == 2);
  CHECK(r.lightScales[2] == 0.f);
  CHECK(r.lightScales[3] == 1.f);
  CHECK(r.lightScales[0] + r.lightScales[1] == 2.f);
  CHECK(r.hasNoiseFloor);
  CHECK(r.verified);
  CHECK(r.verifyPassed);
  CHECK(r.confirmedOnFreshData);
  CHECK(r.reduced);
  CHECK(r.outputPath == (dir / "scene.lsc.pbrt").string());
  CHECK(fs::exists(dir / "scene.lsc.json"));
  CHECK(fs::exists(dir / "scene.lsc.html"));
  std::string json = ReadText(dir / "scene.lsc.json"), html = ReadText(dir / "scene.lsc.html");
  CHECK(json.find("\"lightsAfter\": 2") != std::string::npos);
  CHECK(html.find("data:image/png;base64,iVBOR") != std::string::npos);  // PNG signature in base64
  CHECK(html.find("<svg") != std::string::npos);
  // The light mixer's viewer over the search data, opened on the answer.
  CHECK(html.find("<div class=\"lsc-mixer embedded\" id=\"lsc-mixer\">") != std::string::npos);
  CHECK(html.find("\"initialPreset\": \"" + LscAnswerPresetName(r) + "\"") != std::string::npos);
  CHECK(html.find("id=\"lsc-g3\"") != std::string::npos);  // the four groups' pixel blocks
  CHECK(json.find("\"viewer\": {\"embedded\": true") != std::string::npos);
  auto out = ParseFiles({r.outputPath});
  CHECK(out->lights.size() == 2);
  CHECK(ReadText(r.outputPath).find("\"rgb scale\" [2 2 2]") != std::string::npos);

  // The GA through the same driver, binary mode: removes the dark light.
  o.optimizer = "ga";
  o.optimizerSettings = {{"ga-mode", "binary"}, {"ga-generations", "60"}};
  o.outputPath = (dir / "ga.pbrt").string();
  LscResult g = LightSourceCleaner(o).Run(*scene, first.image, cb);
  CHECK(g.lightScales[2] == 0.f);
  CHECK(g.trace.size() == 60);
  CHECK(fs::exists(dir / "ga.html"));
  // The viewer over its size cap: left out, with a message in the report
  // and the log (the still images stay).
  o.reportViewerMiB = 0.001;
  o.outputPath = (dir / "capped.pbrt").string();
  std::vector<std::string> log;
  o.log = [&](const std::string &line) { log.push_back(line); };
  LightSourceCleaner(o).Run(*scene, first.image, cb);
  const std::string capped = ReadText(dir / "capped.html");
  CHECK(capped.find("class=\"lsc-mixer") == std::string::npos);
  CHECK(capped.find("interactive viewer is left out") != std::string::npos);
  CHECK(capped.find("data:image/png;base64,iVBOR") != std::string::npos);
  CHECK(ReadText(dir / "capped.json").find("\"viewer\": {\"embedded\": false") != std::string::npos);
  CHECK(std::count_if(log.begin(), log.end(), [](const std::string &l) {
          return l.find("interactive viewer is left out") != std::string::npos;
        }) == 1);
  // Off: neither a viewer nor a message.
  o.reportViewerMiB = 0;
  o.outputPath = (dir / "off.pbrt").string();
  LightSourceCleaner(o).Run(*scene, first.image, cb);
  const std::string off = ReadText(dir / "off.html");
  CHECK(off.find("class=\"lsc-mixer") == std::string::npos);
  CHECK(off.find("left out") == std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("lsc cleaner: duplicate lights are merged exactly, in every answer and in the original") {
  fs::path dir = TempDir("duplicates");
  { std::ofstream(dir / "scene.pbrt") << kScene; }
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  LscRender first = FakeRender(*scene, {}, 1);
  LscOptions o;
  o.objective = LscObjective::Lights;
  o.writeScene = o.writeReport = false;
  LscRenderer cb = [](const LscRenderRequest &req) { return FakeRender(req); };
  LscResult r = LightSourceCleaner(o).Run(*scene, first.image, cb);
  CHECK(r.duplicateLights == 1);  // "A again" duplicates A
  // The original with only the twin merged: confirmed with no change, one
  // light fewer, whatever the noise of the twins' buffers.
  const auto mergedOriginal = std::find_if(r.candidates.begin() + 1, r.candidates.end(), [](const LscCandidate &c) {
    return c.groupScales == std::vector<float>{2.f, 0.f, 1.f, 1.f};
  });
  REQUIRE(mergedOriginal != r.candidates.end());
  CHECK(mergedOriginal->confirmed);
  CHECK(mergedOriginal->lights == 3);
  CHECK(mergedOriginal->duplicatesMerged == 1);
  CHECK(mergedOriginal->change.upper.meanDeltaE == 0);
  // No answer keeps both twins on.
  for (size_t i = 1; i < r.candidates.size(); ++i)
    CHECK((r.candidates[i].groupScales[0] == 0.f || r.candidates[i].groupScales[1] == 0.f));
  CHECK(r.lightsAfter == 2);
  CHECK(r.lightScales[0] == 2.f);
  CHECK(r.lightScales[1] == 0.f);
  // Off: no merge, no merged original.
  o.mergeDuplicates = false;
  r = LightSourceCleaner(o).Run(*scene, first.image, cb);
  CHECK(r.duplicateLights == 0);
  for (const LscCandidate &c : r.candidates) CHECK(c.duplicatesMerged == 0);
  CHECK(std::none_of(r.candidates.begin(), r.candidates.end(), [](const LscCandidate &c) {
    return c.groupScales == std::vector<float>{2.f, 0.f, 1.f, 1.f};
  }));
  fs::remove_all(dir);
}

TEST_CASE("lsc cleaner: the time objective adds pilot seeds where fireflies leave the prediction imprecise") {
  fs::path dir = TempDir("fireflies");
  { std::ofstream(dir / "scene.pbrt") << kScene; }
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  LscRender first = FakeRender(*scene, {}, 1);
  // The pilot renders (and only they) get fireflies: one pixel in 300 per
  // seed is 40 times brighter than the image, which makes a two-seed
  // variance a handful of outliers (the watch_extra case).
  // Pilots cost pilotCost of the toy's cost: the added seeds may cost at
  // most what the buffers and the first pilots did.
  double pilotCost = 0.1;
  int originalPilots = 0;  // pilot renders of the original light set
  LscRenderer cb = [&pilotCost, &originalPilots](const LscRenderRequest &req) {
    LscRender r = FakeRender(req);
    if (req.title.rfind("LSC pilot", 0) != 0) return r;
    originalPilots += req.lightScales.empty();
    r.cpuSeconds *= pilotCost;
    r.wallSeconds *= pilotCost;
    AddFireflies(&r.image, req.seed * 0x9E3779B97F4A7C15ull + 12345);
    return r;
  };
  LscOptions o;
  o.outputPath = (dir / "out.pbrt").string();
  o.writeReport = false;
  LscResult r = LightSourceCleaner(o).Run(*scene, first.image, cb);
  MESSAGE("fireflies: " << r.choiceReason << "; the original piloted " << originalPilots << " times");
  REQUIRE(r.reduced);
  const LscCandidate &c = r.Chosen(), &orig = r.candidates[0];
  // Every pilot render of the original counts in the choice, the outlook's
  // too: none is rendered twice.
  CHECK(originalPilots == orig.pilotSeeds);
  CHECK(c.pilotSeeds > 2);
  CHECK(c.pilotSeeds <= o.maxPilotSeeds);
  CHECK(orig.pilotSeeds == c.pilotSeeds);  // both sides of the ratio
  const bool precise = c.predictedSpeedupHigh <= (1 + o.pilotPrecision) * c.predictedSpeedup &&
                       c.predictedSpeedup <= (1 + o.pilotPrecision) * c.predictedSpeedupLow;
  CHECK((precise || c.pilotSeeds + 2 > o.maxPilotSeeds));
  // Without the refinement the same renders leave it imprecise.
  o.maxPilotSeeds = 2;
  LscResult two = LightSourceCleaner(o).Run(*scene, first.image, cb);
  MESSAGE("fireflies, two seeds: " << two.choiceReason);
  CHECK(two.candidates[0].pilotSeeds == 2);
  REQUIRE(two.candidates.size() == r.candidates.size());
  const LscCandidate &c2 = two.candidates[size_t(r.chosen)];  // the same light set, piloted with two seeds
  REQUIRE(c2.lights == c.lights);
  CHECK(c2.pilotSeeds == 2);
  CHECK(c2.predictedSpeedupHigh / c2.predictedSpeedupLow > c.predictedSpeedupHigh / c.predictedSpeedupLow);
  // Dear pilots: seeds that would cost more than the renders so far are not added.
  o.maxPilotSeeds = 8;
  pilotCost = 10;
  LscResult dear = LightSourceCleaner(o).Run(*scene, first.image, cb);
  MESSAGE("fireflies, dear pilots: " << dear.choiceReason << "; the original's pilot seeds "
                                     << dear.candidates[0].pilotSeeds);
  CHECK(dear.candidates[0].pilotSeeds < o.maxPilotSeeds);
  fs::remove_all(dir);
}

TEST_CASE("lsc cleaner: the same seed gives the same answer whatever the renders' times") {
  fs::path dir = TempDir("load");
  { std::ofstream(dir / "scene.pbrt") << kScene; }
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  LscRender first = FakeRender(*scene, {}, 1);
  // The toy's pilots with fireflies (so that pilots are added) and its CPU
  // seconds swinging by up to +-40 % from render to render, as a loaded
  // machine's do; its rays are counted: 1000 per light on per sample.
  uint64_t load = 0;
  LscRenderer cb = [&load](const LscRenderRequest &req) {
    LscRender r = FakeRender(req);
    int on = 0;
    for (size_t i = 0; i < req.scene->lights.size(); ++i) on += req.lightScales.empty() || req.lightScales[i] != 0;
    r.rays = int64_t(1000) * on * std::max<int64_t>(1, r.image.samplesPerPixel);
    load = load * 6364136223846793005ull + 1442695040888963407ull;
    r.cpuSeconds *= 0.6 + 0.8 * double(load >> 11) / double(1ull << 53);
    if (req.title.rfind("LSC pilot", 0) == 0) AddFireflies(&r.image, req.seed * 0x9E3779B97F4A7C15ull + 12345);
    return r;
  };
  LscOptions o;
  o.writeScene = o.writeReport = false;
  auto predictions = [](const LscResult &r) {
    std::vector<double> v;
    for (const LscCandidate &c : r.candidates) v.push_back(c.piloted ? c.predictedSpeedup : 0);
    return v;
  };
  load = 1;
  const LscResult a = LightSourceCleaner(o).Run(*scene, first.image, cb);
  load = 2;
  const LscResult b = LightSourceCleaner(o).Run(*scene, first.image, cb);
  MESSAGE("rays: " << a.choiceReason << " | " << b.choiceReason);
  CHECK(a.cost == LscCost::Rays);
  CHECK(a.chosen == b.chosen);
  CHECK(a.groupScales == b.groupScales);
  CHECK(a.totalSpp == b.totalSpp);
  CHECK(predictions(a) == predictions(b));
  CHECK(std::any_of(a.candidates.begin() + 1, a.candidates.end(), [](const LscCandidate &c) { return c.piloted; }));
  // Measured CPU seconds: the predictions follow the load.
  o.cost = LscCost::Cpu;
  load = 1;
  const LscResult c = LightSourceCleaner(o).Run(*scene, first.image, cb);
  load = 2;
  const LscResult d = LightSourceCleaner(o).Run(*scene, first.image, cb);
  MESSAGE("cpu: " << c.choiceReason << " | " << d.choiceReason);
  CHECK(predictions(c) != predictions(d));
  fs::remove_all(dir);
}

TEST_CASE("lsc cleaner: the time objective stops rendering buffers when no removal can pay") {
  // Graded fills (the dimfill case) in the toy's images at twice its noise:
  // each removal the bounds allow changes the image by far more than the
  // original's noise at its samples, so at equal quality every answer is
  // slower (the random40 case of bench/README.md, "Hold-out scenes"), while
  // the search keeps finding more to remove as samples grow (at the toy's
  // own noise the confirmation's ladder, WithLadder, confirms the answer at
  // once, and no pass is left to stop).
  fs::path dir = TempDir("outlook");
  std::string text = "LookAt 0 0 5 0 0 0 0 1 0\nCamera \"perspective\"\nWorldBegin\n";
  for (int i = 0; i < 10; ++i)
    text += "LightSource \"point\" \"point from\" [" + std::to_string(i) + " 0 0] \"rgb I\" [" +
            std::to_string(std::pow(0.5, i)) + " 0.5 0.5]\n";
  text += "LightSource \"point\" \"point from\" [0 1 0] \"rgb I\" [1e-6 1e-6 1e-6]\n";  // removable at once
  text += "WorldEnd\n";
  { std::ofstream(dir / "scene.pbrt") << text; }
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  LscRender first = FakeRender(*scene, {}, 1);
  int originalPilots = 0;  // pilot renders of the original light set
  LscRenderer cb = [&originalPilots](const LscRenderRequest &req) {
    originalPilots += req.title.rfind("LSC pilot", 0) == 0 && req.lightScales.empty();
    // Twice the toy's noise at the same cost: a sample of it is a quarter
    // of a toy sample.
    LscRender r = FakeRender(*req.scene, req.lightScales, req.seed, 2, std::max(2, req.spp / 4));
    r.image.samplesPerPixel = req.spp;
    r.cpuSeconds = r.wallSeconds = r.cpuSeconds * 4;
    return r;
  };
  LscOptions o;
  o.outputPath = (dir / "out.pbrt").string();
  o.writeReport = false;
  LscResult r = LightSourceCleaner(o).Run(*scene, first.image, cb);
  MESSAGE("time objective: " << r.totalSpp << " spp; " << r.stopReason << "; " << r.choiceReason
                             << "; the original piloted " << originalPilots << " times, " << r.candidates[0].pilotSeeds
                             << " seeds judged, " << r.lightsAfter << " lights");
  CHECK(!r.reduced);
  // The outlook's pilots of the original are the choice's first seeds: none
  // is rendered twice.
  CHECK(originalPilots == r.candidates[0].pilotSeeds);
  CHECK(r.stopReason.find("does not pay") != std::string::npos);
  CHECK(r.warnings.empty());  // not "no removal was confirmed within the limits: raise --lsc-max-spp"
  // The lights objective has no outlook: it renders on and removes lights.
  o.objective = LscObjective::Lights;
  LscResult fewest = LightSourceCleaner(o).Run(*scene, first.image, cb);
  MESSAGE("lights objective: " << fewest.totalSpp << " spp, " << fewest.lightsAfter << " lights; "
                               << fewest.stopReason);
  CHECK(fewest.reduced);
  CHECK(fewest.stopReason.find("does not pay") == std::string::npos);
  CHECK(r.totalSpp < fewest.totalSpp);
  fs::remove_all(dir);
}

TEST_CASE("lsc cleaner: the verification adds seeds where fireflies leave its measurement imprecise") {
  fs::path dir = TempDir("verify_fireflies");
  { std::ofstream(dir / "scene.pbrt") << kScene; }
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  LscRender first = FakeRender(*scene, {}, 1);
  // The verification renders (and only they) get fireflies, as the pilots
  // in the test above.
  LscRenderer cb = [](const LscRenderRequest &req) {
    LscRender r = FakeRender(req);
    if (req.title.rfind("LSC verification", 0) != 0) return r;
    AddFireflies(&r.image, req.seed * 0x9E3779B97F4A7C15ull + 777);
    return r;
  };
  LscOptions o;
  o.writeScene = o.writeReport = false;
  LscResult r = LightSourceCleaner(o).Run(*scene, first.image, cb);
  REQUIRE(r.verified);
  MESSAGE("fireflies in the verification: measured " << r.measuredSpeedup << "x [" << r.measuredSpeedupLow << ", "
                                                     << r.measuredSpeedupHigh << "], " << r.verifySeeds << " seeds");
  // One round of two more of each: a second would cost more than the first three did.
  CHECK(r.verifySeeds == 5);
  o.maxPilotSeeds = 2;
  LscResult two = LightSourceCleaner(o).Run(*scene, first.image, cb);
  REQUIRE(two.verified);
  CHECK(two.verifySeeds == 2);
  CHECK(two.Chosen().groupScales == r.Chosen().groupScales);  // the same answer measured
  CHECK(two.measuredSpeedupHigh / two.measuredSpeedupLow > r.measuredSpeedupHigh / r.measuredSpeedupLow);
  fs::remove_all(dir);
}

TEST_CASE("lsc cleaner: a failed verification writes <out>.rejected.pbrt, never the output name") {
  fs::path dir = TempDir("rejected");
  { std::ofstream(dir / "scene.pbrt") << kScene; }
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  // A renderer that ignores "scale" in the scene text: the rewritten scene
  // (one twin at "rgb scale" [2 2 2]) renders a quarter darker than decided.
  LscRenderer broken = [](const LscRenderRequest &req) {
    return FakeRender(*req.scene, req.lightScales, req.seed, 2, req.spp, /*ignoreScaleParam=*/true);
  };
  LscOptions o;
  o.objective = LscObjective::Lights;
  o.outputPath = (dir / "out.pbrt").string();
  LscResult r = LightSourceCleaner(o).Run(*scene, broken);
  REQUIRE(r.reduced);
  CHECK(r.verified);
  CHECK_FALSE(r.verifyPassed);
  CHECK(r.rejected);
  MESSAGE(r.verifyMessage);
  CHECK_FALSE(fs::exists(dir / "out.pbrt"));
  CHECK(fs::exists(dir / "out.rejected.pbrt"));
  CHECK(fs::exists(dir / "out.json"));
  CHECK(ReadText(dir / "out.json").find("\"rejected\": true") != std::string::npos);
  fs::remove_all(dir);
}

TEST_CASE("lsc cleaner: bad input gives clear errors, trivial inputs trivial answers") {
  fs::path dir = TempDir("bad");
  { std::ofstream(dir / "scene.pbrt") << kScene; }
  auto scene = ParseFiles({(dir / "scene.pbrt").string()});
  LightGroupImage img = FakeRender(*scene, {}, 1).image;
  LscOptions o;
  o.verify = false;
  o.writeReport = false;

  // NaN in a group.
  LightGroupImage nan = img;
  nan.Sum(1, 3)[7] = NAN;
  nan.Sum(1, 3)[100] = INFINITY;
  CHECK_THROWS_WITH_AS(LightSourceCleaner(o).Run(*scene, nan), doctest::Contains("2 NaN/Inf values"), LscError);
  CHECK_THROWS_WITH_AS(LightSourceCleaner(o).Run(*scene, nan), doctest::Contains(img.Groups()[3].name.c_str()), LscError);
  // Buffers of another scene.
  LightGroupImage other = img;
  other.MutableGroups()[1].name = "somethingelse";
  CHECK_THROWS_WITH_AS(LightSourceCleaner(o).Run(*scene, other), doctest::Contains("do not match the scene"), LscError);
  auto three = ParseString("WorldBegin\nLightSource \"point\"\nWorldEnd\n", "three.pbrt", dir.string());
  CHECK_THROWS_AS(LightSourceCleaner(o).Run(*three, img), LscError);
  // Bounds <= 0.
  LscOptions b = o;
  b.bounds.maxP99DeltaE = 0;
  CHECK_THROWS_WITH_AS(LightSourceCleaner(b).Run(*scene, img), doctest::Contains("p99"), LscError);
  b = o;
  b.optimizer = "annealing";
  CHECK_THROWS_AS(LightSourceCleaner(b).Run(*scene, img), LscError);
  // Read-only output folder: clear error, nothing written.
  if (geteuid() != 0) {
    fs::create_directories(dir / "ro");
    chmod((dir / "ro").c_str(), 0555);
    b = o;
    b.outputPath = (dir / "ro" / "x.pbrt").string();
    CHECK_THROWS_WITH_AS(LightSourceCleaner(b).Run(*scene, img), doctest::Contains("not writable"), LscError);
    CHECK(fs::is_empty(dir / "ro"));
    chmod((dir / "ro").c_str(), 0755);
  } else {
    b = o;
    b.outputPath = "/proc/lsc_cleaner_test.pbrt";
    CHECK_THROWS_WITH_AS(LightSourceCleaner(b).Run(*scene, img), doctest::Contains("cannot write"), LscError);
    CHECK_FALSE(fs::exists("/proc/lsc_cleaner_test.pbrt"));
  }
  // No lights: the trivial answer, the scene written unchanged.
  auto none = ParseString("WorldBegin\nShape \"sphere\"\nWorldEnd\n", (dir / "none.pbrt").string(), dir.string());
  LightGroupImage empty(8, 8, {}, 1);
  empty.SetUnitWeights(0);
  b = o;
  b.outputPath = (dir / "none.lsc.pbrt").string();
  // The time objective writes no scene when the original is the answer ...
  LscResult r = LightSourceCleaner(b).Run(*none, empty);
  CHECK(r.lightsBefore == 0);
  CHECK(r.lightsAfter == 0);
  CHECK_FALSE(r.reduced);
  CHECK_FALSE(fs::exists(dir / "none.lsc.pbrt"));
  // ... the lights objective writes it unchanged.
  b.objective = LscObjective::Lights;
  r = LightSourceCleaner(b).Run(*none, empty);
  CHECK(ReadText(dir / "none.lsc.pbrt") == "WorldBegin\nShape \"sphere\"\nWorldEnd\n");
  // One essential light.
  auto one = ParseString("WorldBegin\nLightSource \"point\" \"point from\" [1 0 0]\nWorldEnd\n",
                         (dir / "one.pbrt").string(), dir.string());
  b.outputPath = (dir / "one.lsc.pbrt").string();
  r = LightSourceCleaner(b).Run(*one, FakeRender(*one, {}, 3).image);
  CHECK(r.lightsAfter == 1);
  CHECK(r.lightScales == std::vector<float>{1});
  CHECK(r.withinBounds);
  // One half only: works, with a warning that there is no noise floor.
  r = LightSourceCleaner(b).Run(*scene, FakeRender(*scene, {}, 3, 1).image);
  CHECK(r.lightsAfter == 2);
  CHECK_FALSE(r.hasNoiseFloor);
  fs::remove_all(dir);
}

TEST_CASE("lsc report: base64 and PNG encoding") {
  CHECK(Base64Encode({'M', 'a', 'n'}) == "TWFu");
  CHECK(Base64Encode({'M', 'a'}) == "TWE=");
  CHECK(Base64Encode({'M'}) == "TQ==");
  std::vector<unsigned char> px(4 * 3 * 3, 128);
  std::vector<unsigned char> png = EncodePng(4, 3, px);
  REQUIRE(png.size() > 8);
  CHECK(png[1] == 'P');
  CHECK(png[2] == 'N');
  CHECK(png[3] == 'G');
}
