// LightSourceCleaner: the LSC end to end, as a library (no dependency on the
// app). SceneDescription + light-group buffers -> scales -> rewritten scene
// -> optional verification renders -> report.
//
//   LscOptions o;                        // optimizer, bounds, output, ...
//   LscResult r = LightSourceCleaner(o).Run(scene, buffers, render);
//
// The renderer is passed in as a callback so that this library does not
// depend on it (the app passes a lambda around lsc::Render).
#pragma once
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "film/light_group_image.h"
#include "lsc/ga_optimizer.h"
#include "lsc/scale_problem.h"
#include "lsc/sparse_solver.h"
#include "parser/scene_description.h"

namespace lsc {

class LscError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LscOptions {
  std::string optimizer = "sparse";     // "sparse" | "ga"
  GeneticOptions ga;                    // ga.seed is the GA's seed
  SparseSolverOptions sparse;
  Bounds bounds;
  float exposure = 1.f;
  std::string maskPath;                 // image of the buffers' resolution; weight = its first channel
  std::string outputPath;               // "" = <first scene file's stem>.lsc.pbrt beside it
  bool inPlace = false;
  bool writeScene = true;               // false: optimise and report only
  bool verify = true;                   // needs a render callback
  uint64_t verifySeed = 0x5eed0001;     // the reduced scene's render; +1 for the original's
  bool writeReport = true;
  std::string reportBasePath;           // "" = output path without ".pbrt": <base>.json / <base>.html
  ProgressCallback progress;            // forwarded to the optimizer
};

// A render for verification: the image and its wall time.
struct VerifyRender {
  LightGroupImage image;
  double seconds = 0;
};
// Renders `scene` with per-light scales (empty = all 1) and seed.
using RenderCallback =
    std::function<VerifyRender(const SceneDescription &scene, const std::vector<float> &lightScale, uint64_t seed)>;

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

struct LscResult {
  std::string optimizer;
  std::vector<float> groupScales, lightScales;
  std::vector<LightReport> lights;
  int lightsBefore = 0, lightsAfter = 0, groupsBefore = 0, groupsAfter = 0;
  bool withinBounds = false;
  MetricValues fitMetrics;       // on the fit half (half A, or the only image)
  // The decision metric: with two halves the noise-aware estimate of the true
  // change (scale_problem.h, BoundsChecker), else the only image.
  MetricValues checkMetrics;
  MetricValues fullMetrics;      // plain comparison on the merged image (noise included)
  bool hasNoiseFloor = false;
  MetricValues noiseFloor;       // beauty of half A vs half B
  std::vector<std::string> warnings;
  std::vector<TraceEntry> trace;
  std::vector<int> essentialGroups;
  std::string optimizerNotes;
  // Estimated share of light-sampling work removed: uniform light selection
  // (removed lights / lights) and power-proportional selection (removed
  // lights' share of the image's luminance, a proxy for their power share).
  double estimatedSavingUniform = 0, estimatedSavingPower = 0;
  // Verification.
  bool verified = false, verifyPassed = false;
  MetricValues verifyMetrics;     // reduced vs original, independent renders
  MetricValues verifyNoiseFloor;  // original buffers vs the original's verification render
  // With half-sample sets in both verification renders: the noise-aware
  // estimate of the true change (the verdict); else the verdict is
  // verifyMetrics within the bounds plus the noise floor as slack.
  bool verifyNoiseAware = false;
  MetricValues verifyCheckMetrics;
  MetricValues verifyCheckFloor;  // the same estimate for two renders of the original (slack)
  double originalRenderSeconds = 0, reducedRenderSeconds = 0, measuredSaving = 0;
  std::string verifyMessage;
  // Outputs.
  std::vector<std::string> writtenFiles;  // scene files, then report files
  std::string outputPath, reportJsonPath, reportHtmlPath;
  std::vector<std::string> topLevelFiles;  // what to render the result with (outputPath first)
  // Timings (seconds).
  double optimizeSeconds = 0, rewriteSeconds = 0, verifySeconds = 0, totalSeconds = 0;
  // Images for the report: merged beauty of the buffers and the candidate.
  int width = 0, height = 0;
  std::vector<float> originalImage, reducedImage;
  float exposure = 1.f;
  Bounds bounds;
};

class LightSourceCleaner {
 public:
  explicit LightSourceCleaner(LscOptions options = {}) : options_(std::move(options)) {}
  // Throws LscError (bad buffers, bounds, mask, output) with a clear message.
  LscResult Run(const SceneDescription &scene, const LightGroupImage &buffers,
                const RenderCallback &render = {}) const;
  const LscOptions &Options() const { return options_; }

 private:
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

}  // namespace lsc
