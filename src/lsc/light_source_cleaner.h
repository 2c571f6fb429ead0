// LightSourceCleaner: the LSC end to end, as a library (no dependency on the
// renderer, which is passed in as a callback).
//
//   LscOptions o;                                   // bounds, objective, output, ...
//   LscResult r = LightSourceCleaner(o).Run(scene, renderer);          // renders its own buffers
//   LscResult r = LightSourceCleaner(o).Run(scene, renderer, &buffers); // given buffers
//
// Run() is a sequence of named stages (each a method of the run, in
// light_source_cleaner.cpp), and the result is grouped the same way:
//
//  1. Problem   the buffers' groups must be the scene's; which groups the
//               rewriter can change; mask.
//  2. Optimise  the registered optimizer (scale_optimizer.h) on the search
//               data: an answer and a frontier of answers with fewer lights,
//               and a ladder of answers at the confirmation's stricter
//               levels, the ones fresh data can confirm (LscRun::WithLadder).
//               Lights that duplicate another up to power (duplicate_lights.h)
//               are found in the scene text.
//  3. Decide    the answers are CONFIRMED on data the search has not seen: a
//               fresh pass of the buffers (another seed), judged by the
//               ChangeEstimator's upper confidence bounds
//               (change_estimate.h) at `confidence` for all bounds, answers
//               and passes together (an intersection-union test over the
//               bounds, a fixed sequence over the answers, the level split
//               over the passes: LscRun::Confirm). Samples are
//               added in passes (--lsc-spp auto): the search data grows by
//               each confirmation pass, and passes continue until a confirmed
//               answer is not improved on by more samples, or a limit. Then
//               the objective picks among the confirmed answers: the
//               shortest predicted equal-quality render time (pilot renders,
//               see equal_quality_time.h) or the fewest lights. Before that,
//               duplicates are merged in every answer (the same image in
//               expectation), and the original with only its duplicates
//               merged is an answer of its own.
//  4. Rewrite   the answer as scene text, in memory (scene_rewriter.h).
//  5. Verify    independent renders of the rewritten scene (parsed from that
//               text) and of the original at the scene's own settings: the
//               MEASURED equal-quality speed-up, and the verdict: the
//               rewritten scene fails when its change against the original
//               is confidently outside the bounds.
//  6. Report    the files: the rewritten scene under the output name, or
//               "<out>.rejected.pbrt" when verification failed; the JSON and
//               HTML report.
#pragma once
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "film/light_group_image.h"
#include "lsc/scale_optimizer.h"
#include "lsc/scale_problem.h"
#include "parser/scene_description.h"

namespace lsc {

class LscError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class LscObjective {
  Time,    // shortest predicted equal-quality render time (default)
  Lights,  // fewest lights
};

// What a render's cost per sample is, for the time objective's predictions
// (pilots, outlook, the added seeds' budget).
enum class LscCost {
  // Rays traced per sample: counted, so the same seed gives the same answer
  // whatever the machine's load (measured CPU seconds of a few-second pilot
  // swing by 10-40 % under load, and with them the choice). Where lights
  // are removed, the rays per sample change as the shadow rays do (a light
  // sample with nothing to connect traces none); the shading and light
  // selection work per ray is taken as the same. The verification still
  // measures CPU seconds, and bench_speedup the prediction's error.
  Rays,
  Cpu,  // measured CPU seconds of the render phase
};

struct LscOptions {
  // ---- search ----
  std::string optimizer = "sparse";     // a ScaleOptimizerRegistry name
  SettingValues optimizerSettings;      // the optimizer's own settings ("ga-generations", ...)
  Bounds bounds;
  float exposure = 1.f;
  std::string maskPath;                 // image of the buffers' resolution; weight = its first channel
  // The optimizers' checks: estimate + searchZ x se inside the bounds.
  double searchZ = 0.5;
  // Auto samples: when the search does not improve on the confirmed answer,
  // a search at this z (0 = the point estimate) decides whether more samples
  // could: passes stop when it does not find fewer lights either.
  double optimisticZ = 0;
  // Time objective: more samples are spent on a smaller answer only when it
  // removes at least this fraction of the confirmed answer's lights (and at
  // least two): one light more or less is rarely worth doubling the samples
  // for render time, and chasing it can cost more than the scene's frames
  // save. The lights objective chases every light.
  double timeChaseFraction = 0.1;
  ChangeEstimatorOptions estimator;
  // ---- decision ----
  // Confidence that the true (noise-free) change is within every bound.
  double confidence = 0.95;
  LscObjective objective = LscObjective::Time;
  LscCost cost = LscCost::Rays;
  // Samples per pixel of the buffers: 0 = auto (passes until the decision is
  // confident, within maxSpp and maxSeconds); > 0 = one search pass of that
  // many samples and one confirmation pass of as many.
  int spp = 0;
  int maxSpp = 1024;                    // auto: search + confirmation samples at most
  double maxSeconds = 0;                // auto: no pass that would end later than this (0 = no limit)
  int sceneSpp = 16;                    // the scene's own samples per pixel (the first pass; pilots' scale)
  uint64_t seed = 0;                    // of the buffer passes (pass k: seed + k)
  // Time objective: pilot renders of the original and of up to maxPilots
  // answers at pilotSpp (0 = the scene's own sceneSpp, at least 8: the
  // regime the user renders in, and precise enough to rank candidates).
  int pilotSpp = 0;
  int maxPilots = 3;
  // More pilot seeds (two at a time, for the original and the leading
  // answer) until the leading answer's 95 % interval is within
  // +-pilotPrecision of its prediction, up to maxPilotSeeds per light set
  // and as long as the added renders cost no more than the buffers and first pilots did.
  double pilotPrecision = 0.25;
  int maxPilotSeeds = 8;
  // The same for the verification's measured speed-up (its renders of the
  // reduced and of the original scene): seeds until the variances' share of
  // its interval is within +-verifyPrecision, finer than the pilots' so that
  // a prediction can be told from its measurement. Added renders cost at
  // most what its first two pairs did.
  double verifyPrecision = 0.15;
  // Lights that duplicate another up to power (duplicate_lights.h) are
  // merged into it in every answer and in a copy of the original: the same
  // image in expectation, known from the scene text, with fewer lights.
  bool mergeDuplicates = true;
  // ---- outputs ----
  std::string outputPath;               // "" = <first scene file's stem>.lsc.pbrt beside it
  bool inPlace = false;
  bool writeScene = true;               // false: optimise and report only
  bool writeReport = true;
  std::string reportBasePath;           // "" = output path without ".pbrt": <base>.json / <base>.html
  // false: the output names come from the scene (app/outputs.h), and no file
  // the LSC writes may exist already: an error before any is written.
  bool replaceExisting = true;
  // The report's interactive viewer (the light mixer's, over the buffers):
  // its pixel data at most this many MiB of the HTML file; 0 = none.
  double reportViewerMiB = 32;
  bool verify = true;                   // needs a renderer
  // Pilots and verification: verifySeed + (seed << 32) + an offset per
  // render (the reduced scene's verification render +0, the original's +1).
  uint64_t verifySeed = 0x5eed0001;
  ProgressCallback progress;            // forwarded to the optimizer
  std::function<void(const std::string &)> log;  // one line per pass and stage (the CLI prints them)
};

// ---- the renderer the LSC calls ----
struct LscRenderRequest {
  const SceneDescription *scene = nullptr;
  std::vector<float> lightScales;       // per SceneDescription::lights index; empty = as in the scene
  uint64_t seed = 0;
  int spp = 0;                          // 0 = the scene's own
  std::string title;                    // what the render is for ("LSC pass 2"): a progress bar's title
};
struct LscRender {
  LightGroupImage image;                // two half-sample sets
  double wallSeconds = 0, cpuSeconds = 0;  // of the render phase (scene build excluded)
  int64_t rays = 0;                        // rays traced (closest hit and shadow); 0: not counted
};
using LscRenderer = std::function<LscRender(const LscRenderRequest &)>;

// ---- the result, grouped by stage ----
struct LightReport {
  int light = -1;
  std::string location;      // file:line:column
  std::string type;          // "point", "diffuse" (area), ...
  bool isArea = false;
  int group = -1;
  std::string groupName;
  bool kept = true;
  float scale = 1.f;
  double contributionShare = 0;  // this light's share of the beauty's luminance (group share / lights in group)
  bool editable = true;
  std::string note;              // why not editable
};

// One buffer pass: search data or confirmation.
struct LscPass {
  int spp = 0;
  double wallSeconds = 0, cpuSeconds = 0;
  std::string role;              // "search", "confirmation (then search)"
  int candidateLights = -1;      // the search's answer after this pass (lights kept)
  bool confirmed = false;        // confirmation pass: the answer it judged passed
};

// A candidate answer and what is known of it.
struct LscCandidate {
  std::vector<float> groupScales;
  int lights = 0;
  ChangeEstimate change;         // on the confirmation data (or the search data when unconfirmed)
  bool confirmed = false;
  // Lights the exact-duplicate merge removed from this answer (its change is
  // the unmerged answer's, whose image it has in expectation); the original
  // merged alone is a candidate of its own, confirmed with no change.
  int duplicatesMerged = 0;
  // Time objective: pilot measurements and the predicted equal-quality speed-up.
  bool piloted = false;
  double pilotCpuPerSpp = 0, pilotVariance = 0;  // relMSE-normalised variance per sample
  double pilotCostPerSpp = 0;                    // in LscOptions::cost's unit (rays or CPU s)
  int pilotSeeds = 0;                            // pilot renders (one per seed) behind them
  double predictedSpeedup = 0, predictedSpeedupLow = 0, predictedSpeedupHigh = 0;
};

struct LscResult {
  // 1. Problem
  int lightsBefore = 0, groupsBefore = 0, width = 0, height = 0;
  std::vector<LightReport> lights;   // filled in 3 for the chosen answer
  std::vector<int> fixedGroups;
  int duplicateLights = 0;           // lights that duplicate an earlier one up to power (merged)
  LightGroupImage searchBuffers;     // every search pass merged (what the decision saw last)
  // 2. Optimise
  std::string optimizer, optimizerNotes, iterationLabel, traceLabel;
  std::vector<TraceEntry> trace;     // of the last search
  std::vector<int> essentialGroups;
  double optimizeSeconds = 0;
  // 3. Decide
  std::vector<LscPass> passes;
  int searchSpp = 0, confirmationSpp = 0, totalSpp = 0;
  std::string stopReason;            // why no more passes
  bool confirmedOnFreshData = false; // false: decided on the search data (no renderer, or --lsc-buffers without passes)
  double confidence = 0.95, decisionZ = 0;
  std::vector<LscCandidate> candidates;  // the original first, then the answers judged
  int chosen = 0;                    // index into candidates (0 = the original: nothing changes)
  std::string choiceReason;
  LscObjective objective = LscObjective::Time;
  LscCost cost = LscCost::Rays;
  std::vector<float> groupScales, lightScales;
  int lightsAfter = 0, groupsAfter = 0;
  bool withinBounds = false;         // the chosen answer is confidently within the bounds
  MetricValues searchMetrics;        // the search's own check of the answer (estimate)
  MetricValues fullMetrics;          // plain comparison of the merged search images (noise included)
  bool hasNoiseFloor = false;
  MetricValues noiseFloor;           // beauty of half A vs half B of the search data
  double acquireSeconds = 0, decideSeconds = 0;
  // 4. Rewrite
  bool reduced = false;              // an answer other than the original was chosen
  std::vector<std::string> topLevelFiles;  // what to render the result with (outputPath first)
  double rewriteSeconds = 0;
  // 5. Verify
  bool verified = false, verifyPassed = false;
  ChangeEstimate verifyChange;       // rewritten scene's render vs the original (search data)
  MetricValues verifyPlain;          // plain comparison of the two independent renders
  double originalRenderSeconds = 0, reducedRenderSeconds = 0;  // CPU s of the render phase
  double originalVariance = 0, reducedVariance = 0, reducedBias2 = 0;  // relMSE units, per sample
  double measuredSpeedup = 0, measuredSpeedupLow = 0, measuredSpeedupHigh = 0;
  int verifySeeds = 0;  // renders of each scene behind them
  std::string verifyMessage;
  double verifySeconds = 0;
  // 6. Report
  std::vector<std::string> writtenFiles;  // scene files, then report files
  std::string outputPath, reportJsonPath, reportHtmlPath;
  bool rejected = false;             // verification failed: written as <out>.rejected.pbrt
  // All stages
  std::vector<std::string> warnings;
  double totalSeconds = 0, renderCpuSeconds = 0;  // the LSC's own renders (buffers, pilots, verification)
  // Images for the report: merged beauty of the search data and the answer.
  std::vector<float> originalImage, reducedImage;
  float exposure = 1.f;
  Bounds bounds;

  // The chosen candidate (an empty one when there are none, e.g. a result
  // filled by hand).
  const LscCandidate &Chosen() const {
    static const LscCandidate none;
    return chosen >= 0 && size_t(chosen) < candidates.size() ? candidates[size_t(chosen)] : none;
  }
};

class LightSourceCleaner {
 public:
  explicit LightSourceCleaner(LscOptions options = {}) : options_(std::move(options)) {}
  // Renders its own buffers with `render` (which may not be empty).
  LscResult Run(const SceneDescription &scene, const LscRenderer &render) const;
  // Starts from given buffers (two halves for any confidence); `render`
  // (may be empty: no confirmation, no objective, no verification) adds
  // confirmation passes, pilots and verification renders.
  LscResult Run(const SceneDescription &scene, const LightGroupImage &buffers, const LscRenderer &render = {}) const;
  const LscOptions &Options() const { return options_; }

 private:
  LscResult RunImpl(const SceneDescription &scene, const LightGroupImage *buffers, const LscRenderer &render) const;
  LscOptions options_;
};

// The buffers' groups must be the scene's (names and, when stored, light
// lists; see scene/light_groups.h). Returns each buffer group's light list
// (from the scene when the buffers carry none). Throws LscError naming the
// first difference.
std::vector<std::vector<int>> CheckBuffersMatchScene(const SceneDescription &scene, const LightGroupImage &buffers);
// Throws LscError naming the group and the count of NaN/Inf values (and the
// first pixel) when any accumulator is not finite.
void CheckBuffersFinite(const LightGroupImage &buffers);
// Default output path: "<dir>/<stem>.lsc.pbrt" of the first scene file.
std::string DefaultLscOutputPath(const SceneDescription &scene);
// "<dir>/<stem>.rejected.pbrt" of an output path.
std::string RejectedOutputPath(const std::string &outputPath);

}  // namespace lsc
