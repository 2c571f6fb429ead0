#include "lsc/light_source_cleaner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "image/image_io.h"
#include "lsc/duplicate_lights.h"
#include "lsc/equal_quality_time.h"
#include "lsc/report.h"
#include "lsc/scene_rewriter.h"
#include "parser/parser.h"
#include "scene/light_groups.h"

namespace lsc {

namespace fs = std::filesystem;

namespace {
// Seeds rendered of each light set before its equal-quality variance is
// judged, by the time objective's pilots and by the verification: three
// give that variance a standard error over the seeds (equal_quality_time.h).
constexpr int kFirstSeeds = 3;
}  // namespace

std::string DefaultLscOutputPath(const SceneDescription &scene) {
  if (scene.files.Count() == 0) return "scene.lsc.pbrt";
  fs::path p(scene.files.Get(0).path);
  if (p.empty() || p == "-") return "scene.lsc.pbrt";
  return (p.parent_path() / (p.stem().string() + ".lsc.pbrt")).string();
}

std::string RejectedOutputPath(const std::string &outputPath) {
  fs::path p(outputPath);
  return (p.parent_path() / (p.stem().string() + ".rejected.pbrt")).string();
}

std::vector<std::vector<int>> CheckBuffersMatchScene(const SceneDescription &scene, const LightGroupImage &buffers) {
  std::vector<LightGroup> expected = BuildLightGroups(scene);
  const std::vector<LightGroup> &got = buffers.Groups();
  std::ostringstream why;
  // Groups that are not lights ("ao", ...) may be present in the buffers in
  // addition; they are kept at scale 1.
  std::vector<std::vector<int>> lights(got.size());
  size_t e = 0;
  for (size_t g = 0; g < got.size(); ++g) {
    if (e < expected.size() && got[g].name == expected[e].name) {
      if (!got[g].lights.empty() && got[g].lights != expected[e].lights) {
        why << "group " << g << " ('" << got[g].name << "') holds other lights in the buffers than in the scene";
        break;
      }
      lights[g] = expected[e].lights;
      ++e;
    } else if (got[g].lights.empty() && (e >= expected.size() || got[g].name != expected[e].name)) {
      bool isLightGroup = false;
      for (const LightGroup &x : expected) isLightGroup = isLightGroup || x.name == got[g].name;
      if (isLightGroup) {
        why << "group " << g << " is '" << got[g].name << "' in the buffers but '"
            << (e < expected.size() ? expected[e].name : std::string("<none>")) << "' in the scene";
        break;
      }
      // A non-light contribution: no lights.
    } else {
      why << "group " << g << " is '" << got[g].name << "' in the buffers but "
          << (e < expected.size() ? "'" + expected[e].name + "'" : std::string("the scene has no more groups"))
          << " in the scene";
      break;
    }
  }
  if (why.str().empty() && e != expected.size())
    why << "the scene's group '" << expected[e].name << "' (and " << expected.size() - e - 1
        << " more) is missing from the buffers";
  if (!why.str().empty())
    throw LscError("light-group buffers do not match the scene (" + std::to_string(got.size()) +
                   " groups in the buffers, " + std::to_string(expected.size()) +
                   " light groups in the scene): " + why.str() +
                   "; were the buffers rendered from another scene or version of it?");
  return lights;
}

void CheckBuffersFinite(const LightGroupImage &b) {
  const size_t n = size_t(b.NumPixels());
  for (int h = 0; h < b.NumHalves(); ++h) {
    const float *w = b.Weight(h);
    for (size_t p = 0; p < n; ++p)
      if (!std::isfinite(w[p]))
        throw LscError("light-group buffers: non-finite filter weight at pixel (" + std::to_string(p % b.Width()) +
                       ", " + std::to_string(p / b.Width()) + ")");
    for (int g = 0; g < b.NumGroups(); ++g) {
      const float *s = b.Sum(h, g);
      size_t bad = 0, first = 0;
      for (size_t i = 0; i < 3 * n; ++i)
        if (!std::isfinite(s[i])) {
          if (!bad) first = i / 3;
          ++bad;
        }
      if (bad)
        throw LscError("light-group buffers: group '" + b.Groups()[size_t(g)].name + "' has " +
                       std::to_string(bad) + " NaN/Inf values" + (b.NumHalves() > 1 ? " in half " + std::to_string(h) : "") +
                       " (first at pixel (" + std::to_string(first % size_t(b.Width())) + ", " +
                       std::to_string(first / size_t(b.Width())) + "))");
    }
  }
}

namespace {

using Clock = std::chrono::steady_clock;
double Since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

int LightsOn(const std::vector<float> &scales, const std::vector<std::vector<int>> &groupLights) {
  int n = 0;
  for (size_t g = 0; g < scales.size(); ++g)
    if (scales[g] != 0) n += std::max<int>(1, int(groupLights[g].size()));
  return n;
}

// True when every half holds at least one sample somewhere (a render with
// fewer than two samples per pixel leaves the second half empty).
bool HalvesHaveSamples(const LightGroupImage &img) {
  for (int h = 0; h < img.NumHalves(); ++h) {
    const float *w = img.Weight(h);
    bool any = false;
    for (int p = 0; p < img.NumPixels() && !any; ++p) any = w[p] != 0;
    if (!any) return false;
  }
  return true;
}

// dst += src: sums and weights per half (the two halves stay independent);
// a one-half dst takes both of src's halves.
void Accumulate(LightGroupImage *dst, const LightGroupImage &src) {
  const size_t n = size_t(dst->NumPixels());
  for (int hs = 0; hs < src.NumHalves(); ++hs) {
    const int hd = std::min(hs, dst->NumHalves() - 1);
    for (int g = 0; g < dst->NumGroups(); ++g) {
      float *d = dst->Sum(hd, g);
      const float *s = src.Sum(hs, g);
      for (size_t i = 0; i < 3 * n; ++i) d[i] += s[i];
    }
    float *dw = dst->Weight(hd);
    const float *sw = src.Weight(hs);
    for (size_t p = 0; p < n; ++p) dw[p] += sw[p];
  }
  dst->samplesPerPixel += src.samplesPerPixel;
}

// A run of the cleaner: the stages of LightSourceCleaner::Run as methods,
// in order (light_source_cleaner.h).
class LscRun {
 public:
  LscRun(const LscOptions &o, const SceneDescription &scene, const LscRenderer &render)
      : o_(o), scene_(scene), render_(render), rewriter_(scene), t0_(Clock::now()) {
    R_.optimizer = o.optimizer;
    R_.exposure = o.exposure;
    R_.bounds = o.bounds;
    R_.objective = o.objective;
    R_.cost = o.cost;
    R_.confidence = o.confidence;
  }

  void Problem(const LightGroupImage *given);
  void Decide();
  void Rewrite();
  void Verify();
  void Report();
  LscResult Take() {
    R_.totalSeconds = Since(t0_);
    R_.searchBuffers = std::move(search_);
    return std::move(R_);
  }

 private:
  // Stage 2, called by Decide for each state of the search data.
  ScaleSolution Optimise(double z);
  // Decide's parts.
  LscRender RenderPass(int spp, const std::string &title, uint64_t seed);
  void AddSearchPass(LscRender pass, const std::string &role);
  std::vector<std::vector<float>> PickCandidates(const ScaleSolution &sol) const;
  std::vector<std::vector<float>> WithLadder(std::vector<std::vector<float>> answers);
  double ConfirmZ() const;
  void AddNestedRemovals(std::vector<std::vector<float>> *out) const;
  int MaxConfirmationPasses() const;
  void SortMostLightsFirst(std::vector<std::vector<float>> *answers) const;
  std::vector<std::vector<float>> WithIncumbent(std::vector<std::vector<float>> answers,
                                                const std::vector<LscCandidate> &confirmed) const;
  bool Confirm(const std::vector<std::vector<float>> &answers, const LightGroupImage &fresh,
               std::vector<LscCandidate> *judged);
  // Pilot renders of one light set at the scene's settings: one image per
  // seed (their spread is one render's variance, equal_quality_time.h).
  struct PilotSet {
    std::vector<std::vector<float>> images;
    double cpu = 0, cost = 0, spp = 0;  // cost: LscOptions::cost's unit
  };
  // Samples per pixel of a pilot render: LscOptions::pilotSpp, or the
  // scene's own (at least 8).
  int PilotSpp() const { return o_.pilotSpp > 0 ? o_.pilotSpp : std::max(8, o_.sceneSpp); }
  void AddPilotSeeds(const std::vector<float> &groupScales, int lights, uint64_t seedOffset, int count, PilotSet *p);
  // Per SceneDescription::lights index: each light its group's scale.
  std::vector<float> LightScalesOf(const std::vector<float> &groupScales) const {
    std::vector<float> lightScales(scene_.lights.size(), 1.f);
    for (size_t g = 0; g < groupLights_.size(); ++g)
      for (int l : groupLights_[g]) lightScales[size_t(l)] = groupScales[g];
    return lightScales;
  }
  // An answer that keeps every group at scale 1: the original.
  static bool ChangesNothing(const std::vector<float> &groupScales) {
    return std::all_of(groupScales.begin(), groupScales.end(), [](float v) { return v == 1.f; });
  }
  bool RemovalCannotPay(const ScaleSolution &sol);
  void MergeDuplicates();
  void ChooseByObjective();
  void FillLights();
  // The bounds the decision is on.
  int ActiveBounds() const {
    MetricValues withMask;
    withMask.hasMask = hasMask_;
    int k = 0;
    for (const MetricSpec &m : MetricTable()) k += m.Active(o_.bounds, &withMask);
    return std::max(1, k);
  }
  void Log(const std::string &line) const {
    if (o_.log) o_.log(line);
  }
  ScaleProblem MakeProblem(const LightGroupImage &data) const {
    ScaleProblem P;
    P.buffers = &data;
    P.bounds = o_.bounds;
    P.exposure = o_.exposure;
    P.fixedGroups = fixed_;
    P.mask = mask_;
    P.searchZ = o_.searchZ;
    P.estimator = o_.estimator;
    return P;
  }

  const LscOptions &o_;
  const SceneDescription &scene_;
  const LscRenderer &render_;
  SceneRewriter rewriter_;
  Clock::time_point t0_;
  LscResult R_;
  LightGroupImage search_;                   // all search data so far
  std::vector<std::vector<int>> groupLights_;
  std::vector<bool> fixed_;
  DuplicateLights duplicates_;  // of the editable lights alone in their groups
  std::vector<float> mask_;
  bool hasMask_ = false;
  int passIndex_ = 0;
  // A render's cost in LscOptions::cost's unit: rays, or CPU seconds (also
  // where the renderer counts no rays).
  double Cost(const LscRender &r) const {
    return o_.cost == LscCost::Rays && r.rays > 0 ? double(r.rays) : r.cpuSeconds;
  }
  double renderCost_ = 0;  // Cost of every render so far
  // Cost, CPU s and wall s per spp of the passes of the original.
  std::vector<double> costPerSpp_, cpuPerSpp_, wallPerSpp_;
  // The relative sd of a render's cost per spp: the spread of the original's
  // first two passes, at least 5 % (equal_quality_time.h's timingSd). The
  // predictions take it in their cost's unit; the verification, which
  // measures CPU seconds, in those.
  static double SpreadSd(const std::vector<double> &perSpp) {
    double sd = 0.05;
    if (perSpp.size() >= 2 && perSpp[0] > 0 && perSpp[1] > 0)
      sd = std::max(sd, std::fabs(std::log(perSpp[0] / perSpp[1])) / std::sqrt(2.0));
    return sd;
  }
  double TimingSd() const { return SpreadSd(costPerSpp_); }
  double CpuTimingSd() const { return SpreadSd(cpuPerSpp_); }
  // The seed of a pilot or verification render: verifySeed + offset, in a
  // range of its own for each --seed (whose buffer passes take seed + k), so
  // that runs with other seeds measure with other samples.
  uint64_t RenderSeed(uint64_t offset) const { return o_.verifySeed + offset + (o_.seed << 32); }
  // The time objective's outlook (RemovalCannotPay): the original's pilots,
  // rendered once, each answer's (by group scales), and whether an outlook
  // already said that removal pays. ChooseByObjective starts from them: the
  // same light set at the same spp, so its first seeds are already rendered.
  PilotSet outlookOriginal_;
  std::vector<std::pair<std::vector<float>, PilotSet>> outlookAnswers_;
  bool outlookPays_ = false;
  bool stoppedByOutlook_ = false;
  RewriteResult rewrite_;
  bool haveRewrite_ = false;
  std::unique_ptr<SceneDescription> reducedScene_;
};

// ---- 1. Problem ----
void LscRun::Problem(const LightGroupImage *given) {
  try {
    FindScaleOptimizer(o_.optimizer);
    o_.bounds.Validate();
  } catch (const std::invalid_argument &e) {
    throw LscError(e.what());
  }
  if (!(o_.exposure > 0) || !std::isfinite(o_.exposure)) throw LscError("LSC exposure must be > 0");
  if (!(o_.confidence > 0.5 && o_.confidence < 1)) throw LscError("LSC confidence must be in (0.5, 1)");
  if (o_.spp == 1) throw LscError("--lsc-spp 1: a render of one sample per pixel leaves one half-sample set empty, "
                                  "and the LSC cannot tell noise from change without two; use 2 or more (or auto)");
  if (given) {
    if (given->NumPixels() <= 0) throw LscError("light-group buffers are empty (0 pixels)");
    if (given->NumHalves() < 1) throw LscError("light-group buffers have no sample set");
    CheckBuffersFinite(*given);
    if (given->NumHalves() >= 2 && !HalvesHaveSamples(*given))
      throw LscError("light-group buffers: a half-sample set is empty (" + std::to_string(given->samplesPerPixel) +
                     " sample(s) per pixel): the LSC needs two independent halves to tell noise from change; "
                     "render the buffers with at least 2 samples per pixel");
    search_ = *given;
    R_.passes.push_back({int(given->samplesPerPixel), 0, 0, "search (given buffers)"});
  } else {
    if (!render_) throw LscError("the LSC needs buffers or a renderer");
    const int spp = o_.spp > 0 ? o_.spp : std::max(16, o_.sceneSpp);
    AddSearchPass(RenderPass(spp, "LSC buffers, pass 1", o_.seed + 1), "search");
  }
  groupLights_ = CheckBuffersMatchScene(scene_, search_);

  const int G = search_.NumGroups(), L = int(scene_.lights.size());
  (void)L;
  const std::vector<LightEditability> &ed = rewriter_.Editability();
  fixed_.assign(size_t(G), false);
  for (int g = 0; g < G; ++g) {
    if (groupLights_[size_t(g)].empty()) fixed_[size_t(g)] = true;
    for (int l : groupLights_[size_t(g)])
      if (!ed[size_t(l)].removable || !ed[size_t(l)].scalable) fixed_[size_t(g)] = true;
    if (fixed_[size_t(g)]) R_.fixedGroups.push_back(g);
  }
  if (o_.mergeDuplicates) {
    // Merging moves a light's scale onto another light: both must be
    // editable and alone in their groups, whose scale is then the light's.
    std::vector<bool> mergeable(scene_.lights.size(), false);
    for (int g = 0; g < G; ++g)
      if (!fixed_[size_t(g)] && groupLights_[size_t(g)].size() == 1)
        mergeable[size_t(groupLights_[size_t(g)][0])] = true;
    duplicates_ = FindDuplicateLights(scene_, mergeable);
    R_.duplicateLights = duplicates_.duplicates;
    if (duplicates_.duplicates > 0)
      Log("LSC: " + std::to_string(duplicates_.duplicates) +
          " light(s) duplicate an earlier light up to power: merged into it in every answer");
  }
  if (!o_.maskPath.empty()) {
    Image m;
    std::string err;
    if (!ReadImage(o_.maskPath, &m, &err, false)) throw LscError("LSC mask: " + err);
    if (m.width != search_.Width() || m.height != search_.Height())
      throw LscError("LSC mask " + o_.maskPath + " is " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                     ", the buffers are " + std::to_string(search_.Width()) + "x" + std::to_string(search_.Height()));
    mask_.resize(size_t(m.width) * size_t(m.height));
    for (size_t p = 0; p < mask_.size(); ++p) {
      float w = m.pixels[p * size_t(m.channels)];
      mask_[p] = std::isfinite(w) && w > 0 ? w : 0.f;
    }
    hasMask_ = true;
  }
  R_.lightsBefore = L;
  R_.groupsBefore = G;
  R_.width = search_.Width();
  R_.height = search_.Height();
}

// ---- 2. Optimise ----
ScaleSolution LscRun::Optimise(double z) {
  const auto t = Clock::now();
  const ScaleOptimizerEntry &entry = FindScaleOptimizer(o_.optimizer);
  std::unique_ptr<ScaleOptimizer> opt;
  try {
    opt = entry.create(o_.optimizerSettings, o_.progress);
  } catch (const std::invalid_argument &e) {
    throw LscError(e.what());
  }
  ScaleProblem P = MakeProblem(search_);
  P.searchZ = z;
  ScaleSolution sol = opt->Solve(P);
  R_.optimizeSeconds += Since(t);
  if (z != o_.searchZ) return sol;  // the optimistic search: not the answer's trace
  R_.trace = sol.trace;
  R_.essentialGroups = sol.essentialGroups;
  R_.optimizerNotes = sol.notes;
  R_.iterationLabel = entry.iterationLabel;
  R_.traceLabel = entry.valueLabel;
  return sol;
}

// ---- 3. Decide ----
LscRender LscRun::RenderPass(int spp, const std::string &title, uint64_t seed) {
  LscRenderRequest req;
  req.scene = &scene_;
  req.seed = seed;
  req.spp = spp;
  req.title = title;
  LscRender r = render_(req);
  if (r.image.NumPixels() <= 0) throw LscError(title + ": the render produced no image");
  CheckBuffersFinite(r.image);
  if (r.image.NumHalves() < 2 || !HalvesHaveSamples(r.image))
    throw LscError(title + ": a half-sample set is empty (" + std::to_string(r.image.samplesPerPixel) +
                   " sample(s) per pixel)");
  R_.renderCpuSeconds += r.cpuSeconds;
  renderCost_ += Cost(r);
  if (r.image.samplesPerPixel > 0) {
    costPerSpp_.push_back(Cost(r) / double(r.image.samplesPerPixel));
    cpuPerSpp_.push_back(r.cpuSeconds / double(r.image.samplesPerPixel));
    wallPerSpp_.push_back(r.wallSeconds / double(r.image.samplesPerPixel));
  }
  return r;
}

void LscRun::AddSearchPass(LscRender pass, const std::string &role) {
  LscPass p;
  p.spp = int(pass.image.samplesPerPixel);
  p.wallSeconds = pass.wallSeconds;
  p.cpuSeconds = pass.cpuSeconds;
  p.role = role;
  if (search_.NumPixels() == 0) {
    search_ = std::move(pass.image);
  } else {
    if (pass.image.Width() != search_.Width() || pass.image.Height() != search_.Height() ||
        pass.image.NumGroups() != search_.NumGroups())
      throw LscError("an LSC pass has another shape than the buffers (" + std::to_string(pass.image.Width()) + "x" +
                     std::to_string(pass.image.Height()) + ", " + std::to_string(pass.image.NumGroups()) + " groups)");
    Accumulate(&search_, pass.image);
  }
  R_.passes.push_back(p);
  ++passIndex_;
}

// At most four answers of the frontier are judged (each pass's answers are
// a fixed sequence, see Confirm): the search's answer and up to three
// others, spread over the light counts.
std::vector<std::vector<float>> LscRun::PickCandidates(const ScaleSolution &sol) const {
  std::vector<std::vector<float>> out;
  if (!sol.withinBounds) return out;
  const std::vector<std::vector<float>> &f = sol.frontier.empty()
                                                 ? std::vector<std::vector<float>>{sol.scales}
                                                 : sol.frontier;
  const size_t k = std::min<size_t>(4, f.size());
  for (size_t i = 0; i < k; ++i) {
    // Evenly spaced indices ending at the answer (the last, fewest lights).
    const size_t idx = k == 1 ? f.size() - 1 : (f.size() - 1) - (k - 1 - i) * (f.size() - 1) / (k - 1);
    if (out.empty() || out.back() != f[idx]) out.push_back(f[idx]);
  }
  out.erase(std::remove_if(out.begin(), out.end(), ChangesNothing), out.end());
  AddNestedRemovals(&out);
  return out;
}

// The search often jumps straight to its answer, so the frontier has one
// entry; when fresh data cannot confirm that answer, the light count falls
// back to the original. Removals nested inside the answer (its removed groups,
// the faintest first, the others at scale 1) give the confirmation a fallback
// between the two: lights that add nothing are removed even when the answer's
// last removals cannot be confirmed.
void LscRun::AddNestedRemovals(std::vector<std::vector<float>> *out) const {
  if (out->empty() || out->size() >= 4) return;
  const std::vector<float> &answer = out->back();
  std::vector<std::pair<double, int>> removed;  // (energy, group)
  for (int g = 0; g < int(answer.size()); ++g) {
    if (answer[size_t(g)] != 0.f) continue;
    double e = 0;
    for (float v : search_.GroupRGB(g)) e += std::fabs(double(v));
    removed.push_back({e, g});
  }
  if (removed.size() < 2) return;
  std::sort(removed.begin(), removed.end());
  const size_t extra = std::min(4 - out->size(), removed.size() - 1);
  std::vector<std::vector<float>> nested;
  for (size_t i = 0; i < extra; ++i) {
    // Evenly spaced prefix lengths in [1, removed - 1], longest last.
    const size_t m = extra == 1 ? std::max<size_t>(1, removed.size() / 2)
                                : 1 + (i * (removed.size() - 2)) / (extra - 1);
    std::vector<float> s(answer.size(), 1.f);
    for (size_t j = 0; j < m; ++j) s[size_t(removed[j].second)] = 0.f;
    const int lights = LightsOn(s, groupLights_);
    const bool known = std::any_of(out->begin(), out->end(), [&](const std::vector<float> &o) {
      return o == s || LightsOn(o, groupLights_) == lights;
    }) || std::any_of(nested.begin(), nested.end(), [&](const std::vector<float> &o) { return o == s; });
    if (!known) nested.push_back(std::move(s));
  }
  // Most lights first, the answer (fewest) last, as the frontier is ordered.
  out->insert(out->begin(), nested.begin(), nested.end());
  SortMostLightsFirst(out);
}

// Answers most lights first (stable), as the frontier is ordered.
void LscRun::SortMostLightsFirst(std::vector<std::vector<float>> *answers) const {
  std::stable_sort(answers->begin(), answers->end(), [&](const std::vector<float> &a, const std::vector<float> &b) {
    return LightsOn(a, groupLights_) > LightsOn(b, groupLights_);
  });
}

// The search's answers sit at its bounds at searchZ (0.5) on the search
// data, so the confirmation, at ConfirmZ (about 2.9) on fresh data of the
// same precision, fails them more often than not, pass after pass, while
// more samples let the search remove ever more (fish100: 66, 61, 53, 40, 27
// lights judged and failed at 32-512 spp, only the nested 99 and 83
// confirmed). A ladder of answers the search finds at stricter levels on the
// same data, ConfirmZ + d for d = 0, 1, 2, are the answers this pass can
// confirm: on fresh data an answer at the bound at z + d passes with about
// Phi(d / sqrt 2) = 50 %, 76 %, 92 % (less the winner's curse). They are
// picked on the search data alone, so the fixed sequence keeps its level
// (Confirm), and judged in its order, the most plausible first.
std::vector<std::vector<float>> LscRun::WithLadder(std::vector<std::vector<float>> answers) {
  for (double d : {0.0, 1.0, 2.0}) {
    const ScaleSolution rung = Optimise(ConfirmZ() + d);
    if (!rung.withinBounds || ChangesNothing(rung.scales)) continue;
    if (std::find(answers.begin(), answers.end(), rung.scales) == answers.end()) answers.push_back(rung.scales);
  }
  SortMostLightsFirst(&answers);
  return answers;
}

// The next confirmation judges new answers; the sparsest answer confirmed so
// far is judged again beside them, on the same fresh data, so that a pass
// that confirms none of the new ones still has it (an answer dropped from
// the judged set would be lost, and the time objective could not pilot it).
std::vector<std::vector<float>> LscRun::WithIncumbent(std::vector<std::vector<float>> answers,
                                                      const std::vector<LscCandidate> &confirmed) const {
  const LscCandidate *incumbent = nullptr;
  for (const LscCandidate &c : confirmed)
    if (c.confirmed && (!incumbent || c.lights < incumbent->lights)) incumbent = &c;
  if (!incumbent || std::find(answers.begin(), answers.end(), incumbent->groupScales) != answers.end()) return answers;
  answers.push_back(incumbent->groupScales);
  SortMostLightsFirst(&answers);
  return answers;
}

// How many confirmation passes --lsc-spp auto can render at most: the
// schedule of Decide's loop (each pass as many samples as all before it,
// the last cut at maxSpp), without the time limit (which only stops sooner).
int LscRun::MaxConfirmationPasses() const {
  if (o_.spp > 0) return 1;
  int total = std::max(16, o_.sceneSpp), passes = 0;
  for (;;) {
    int spp = total;
    if (total + spp > o_.maxSpp) {
      spp = o_.maxSpp - total;
      if (spp < std::max(2, total / 4)) break;
    }
    ++passes;
    total += spp;
  }
  return std::max(1, passes);
}

// The confirmation's z: the level 1 - confidence split over the passes
// (Confirm).
double LscRun::ConfirmZ() const { return NormalQuantile(1 - (1 - o_.confidence) / double(MaxConfirmationPasses())); }

// The decision's error rate (tests/README.md, "The decision"): at most
// 1 - confidence that any confirmed answer is in truth outside a bound.
//  - Bounds: an answer is confirmed when the upper bound of EVERY metric is
//    inside its bound: an intersection-union test, whose level is each
//    metric's level; no correction over the bounds.
//  - Answers: judged in an order fixed before the fresh data are seen, each
//    at the pass's level; confirmation stops at the first that fails (the
//    fixed-sequence procedure: the family-wise error is the level of one
//    test). The order is the answers' plausibility on the search data (their
//    largest bounds ratio there, smallest first): the answers are not nested
//    (a nested removal keeps the other scales at 1 while the search's answer
//    refits them), so an order by light count let an implausible answer
//    block a good one behind it (luxballs33: 26 lights without refit, mean
//    deltaE 3.2, before the refit 19-light answer).
//  - Passes: a later pass may confirm what an earlier one did not, so the
//    level is split over the passes the schedule allows (alpha / passes).
bool LscRun::Confirm(const std::vector<std::vector<float>> &answers, const LightGroupImage &fresh,
                     std::vector<LscCandidate> *judged) {
  judged->clear();
  if (answers.empty()) return false;
  const double z = ConfirmZ();
  R_.decisionZ = z;
  const ScaleProblem P = MakeProblem(fresh);
  BoundsChecker checker(P, &fresh, z);
  // The sequence's order, from the search data only.
  std::vector<std::pair<double, const std::vector<float> *>> order;
  {
    const ScaleProblem PS = MakeProblem(search_);
    BoundsChecker onSearch(PS, &search_, z);
    for (const std::vector<float> &s : answers)
      order.push_back({BoundsRatio(onSearch.Check(s, false, false).check, o_.bounds), &s});
  }
  std::stable_sort(order.begin(), order.end(), [&](const auto &a, const auto &b) {
    if (a.first != b.first) return a.first < b.first;
    return LightsOn(*a.second, groupLights_) > LightsOn(*b.second, groupLights_);
  });
  bool any = false, sequenceOpen = true;
  for (const auto &entry : order) {
    const std::vector<float> *s = entry.second;
    LscCandidate c;
    c.groupScales = *s;
    c.lights = LightsOn(*s, groupLights_);
    BoundsChecker::Result r = checker.Check(*s, false, false);
    c.change = r.change;
    // One half-sample set (given buffers without halves, no renderer): the
    // plain comparison of the noisy images decides, without confidence.
    const bool within = r.within && (checker.TwoHalves() || &fresh == &search_);
    c.confirmed = within && sequenceOpen;
    sequenceOpen = c.confirmed;
    any = any || c.confirmed;
    judged->push_back(c);
  }
  // Shown and reported most lights first.
  std::stable_sort(judged->begin(), judged->end(),
                   [](const LscCandidate &a, const LscCandidate &b) { return a.lights > b.lights; });
  return any;
}

void LscRun::Decide() {
  const auto t = Clock::now();
  ScaleSolution sol = Optimise(o_.searchZ);
  std::vector<std::vector<float>> answers = PickCandidates(sol);
  if (render_ && sol.withinBounds) answers = WithLadder(std::move(answers));
  std::vector<LscCandidate> best;  // the last judged set with a confirmed answer
  auto sparsestConfirmed = [&](const std::vector<LscCandidate> &v) {
    int m = R_.lightsBefore;
    for (const LscCandidate &c : v)
      if (c.confirmed) m = std::min(m, c.lights);
    return m;
  };
  auto lightsOf = [&](const ScaleSolution &s) {
    return s.withinBounds ? LightsOn(s.scales, groupLights_) : R_.lightsBefore;
  };
  // Whether an answer of `lights` is worth another pass when `confirmed`
  // lights are confirmed (LscOptions::timeChaseFraction).
  auto worthChasing = [&](int lights, int confirmed) {
    if (lights >= confirmed) return false;
    if (o_.objective == LscObjective::Lights || confirmed >= R_.lightsBefore) return true;
    const int gain = std::max(2, int(std::ceil(o_.timeChaseFraction * confirmed)));
    return confirmed - lights >= gain;
  };
  Log("LSC pass 1: " + std::to_string(search_.samplesPerPixel) + " spp, the search keeps " +
      std::to_string(lightsOf(sol)) + " of " + std::to_string(R_.lightsBefore) + " lights");
  R_.passes.back().candidateLights = lightsOf(sol);
  const bool canConfirm = bool(render_);
  if (!canConfirm) {
    R_.stopReason = search_.NumHalves() >= 2
                        ? "no renderer for a confirmation pass: decided on the search data (its confidence is not "
                          "guaranteed: the search chose the answer on the same noise)"
                        : "one half-sample set and no renderer: decided on the plain comparison of the noisy images, "
                          "without any confidence";
    R_.warnings.push_back(R_.stopReason);
    std::vector<LscCandidate> judged;
    if (!answers.empty()) {
      Confirm(answers, search_, &judged);
      best = judged;
    }
  }
  while (canConfirm) {
    // The confirmation pass: as many samples as the search data (so that it
    // is as precise), fewer when the limits say so.
    const int searchSpp = int(search_.samplesPerPixel);
    int spp = o_.spp > 0 ? o_.spp : searchSpp;
    int total = 0;
    for (const LscPass &p : R_.passes) total += p.spp;
    if (o_.spp <= 0 && total + spp > o_.maxSpp) {
      spp = o_.maxSpp - total;
      if (spp < std::max(2, searchSpp / 4)) {
        R_.stopReason = "reached --lsc-max-spp " + std::to_string(o_.maxSpp);
        break;
      }
    }
    if (o_.maxSeconds > 0 && !wallPerSpp_.empty()) {
      const double predicted = *std::max_element(wallPerSpp_.begin(), wallPerSpp_.end()) * spp;
      if (Since(t0_) + predicted > o_.maxSeconds) {
        R_.stopReason = "the next pass would end after --lsc-time " + std::to_string(o_.maxSeconds) + " s";
        break;
      }
    }
    const int k = passIndex_ + 1;
    LscRender fresh = RenderPass(spp, "LSC buffers, pass " + std::to_string(k) + " (confirmation)", o_.seed + uint64_t(k));
    std::vector<LscCandidate> judged;
    const bool ok = Confirm(answers, fresh.image, &judged);
    if (ok) best = judged;
    AddSearchPass(std::move(fresh), "confirmation, then search");
    R_.passes.back().confirmed = ok;
    {
      std::ostringstream line;
      line << "LSC pass " << k << ": " << spp << " spp, confirmed: ";
      if (judged.empty()) line << "nothing to confirm";
      for (size_t i = 0; i < judged.size(); ++i)
        line << (i ? ", " : "") << judged[i].lights << " lights " << (judged[i].confirmed ? "yes" : "no");
      Log(line.str());
    }
    if (o_.spp > 0) {
      R_.stopReason = "one confirmation pass (--lsc-spp " + std::to_string(o_.spp) + ")";
      break;
    }
    const int bestLights = sparsestConfirmed(best);
    sol = Optimise(o_.searchZ);
    R_.passes.back().candidateLights = lightsOf(sol);
    Log("LSC search on " + std::to_string(search_.samplesPerPixel) + " spp keeps " + std::to_string(lightsOf(sol)) +
        " lights");
    if (worthChasing(lightsOf(sol), bestLights)) {
      if (RemovalCannotPay(sol)) break;
      answers = WithIncumbent(WithLadder(PickCandidates(sol)), best);  // more samples found fewer lights: confirm them next
      continue;
    }
    // The search does not improve on the confirmed answer. Would it at the
    // point estimate (what more samples would show if the change is what it
    // seems)? If not, no better answer is in sight: stop.
    ScaleSolution optimistic = Optimise(o_.optimisticZ);
    if (!worthChasing(lightsOf(optimistic), bestLights)) {
      std::ostringstream why;
      if (bestLights >= R_.lightsBefore) why << "no light can be removed, not even at the search's point estimate";
      else if (lightsOf(optimistic) >= bestLights)
        why << "confirmed; the search finds no answer with fewer lights, not even at its point estimate";
      else
        why << "confirmed; the point estimate's " << lightsOf(optimistic) << " lights remove too few more to be "
            << "worth more samples for render time";
      R_.stopReason = why.str();
      break;
    }
    if (RemovalCannotPay(optimistic)) break;
    Log("LSC: the point estimate suggests " + std::to_string(lightsOf(optimistic)) + " lights: more samples");
    answers = WithIncumbent(WithLadder(PickCandidates(optimistic)), best);
  }
  R_.searchMetrics = sol.estimateMetrics;
  R_.confirmedOnFreshData = canConfirm;
  R_.totalSpp = 0;
  for (const LscPass &p : R_.passes) R_.totalSpp += p.spp;
  R_.searchSpp = int(search_.samplesPerPixel);
  // The candidates: the original first.
  LscCandidate original;
  original.groupScales.assign(size_t(search_.NumGroups()), 1.f);
  original.lights = R_.lightsBefore;
  original.confirmed = true;
  R_.candidates.push_back(original);
  for (LscCandidate &c : best) R_.candidates.push_back(std::move(c));
  bool anyConfirmed = false;
  for (size_t i = 1; i < R_.candidates.size(); ++i) anyConfirmed = anyConfirmed || R_.candidates[i].confirmed;
  if (!anyConfirmed && !stoppedByOutlook_ && R_.stopReason.find("no light") == std::string::npos)
    R_.warnings.push_back("no removal was confirmed within the limits (" + R_.stopReason +
                          "): every light is kept; raise --lsc-max-spp / --lsc-time to try more samples");
  // Noise floor of the search data, for the report.
  if (search_.NumHalves() >= 2) {
    GroupImageView a(search_, 0), b(search_, 1);
    std::vector<float> ia = a.Beauty(), ib = b.Beauty();
    R_.noiseFloor = EvaluateImages(search_.Width(), search_.Height(), ia.data(), ib.data(), o_.exposure, mask_,
                                   o_.bounds.tileSize);
    R_.hasNoiseFloor = true;
  }
  MergeDuplicates();
  R_.acquireSeconds = Since(t);
  ChooseByObjective();
  FillLights();
  R_.decideSeconds = Since(t);
}

void LscRun::AddPilotSeeds(const std::vector<float> &groupScales, int lights, uint64_t seedOffset, int count,
                           PilotSet *p) {
  LscRenderRequest req;
  req.scene = &scene_;
  req.spp = PilotSpp();
  req.title = "LSC pilot (" + std::to_string(lights) + " lights)";
  if (!groupScales.empty()) req.lightScales = LightScalesOf(groupScales);  // empty: the original
  for (int k = 0; k < count; ++k) {
    req.seed = RenderSeed(seedOffset + uint64_t(p->images.size()) * 0x10000);
    LscRender r = render_(req);
    R_.renderCpuSeconds += r.cpuSeconds;
    renderCost_ += Cost(r);
    p->cpu += r.cpuSeconds;
    p->cost += Cost(r);
    p->spp += double(std::max<int64_t>(1, r.image.samplesPerPixel));
    p->images.push_back(GroupImageView(r.image, -1).Beauty());
  }
}

// The time objective's outlook, before another pass of buffers: would the
// answers that pass is for be faster at all? Where every removal costs more
// than it saves (area lights that share the room's light, lights whose
// removal adds more error than it takes noise, cheap light samples: the
// hold-out scenes in bench/README.md), the passes would run to
// --lsc-max-spp, a minute or more, to confirm answers the pilots then
// reject.
//
// Two pilot seeds of the search's answer and of the original (the
// original's rendered once per run) give R, the answer's speed-up if it
// changed nothing (variance x cost per sample), and its speed-up with its
// change at the search's point estimate, R (1 - c) (equal_quality_time.h:
// c = b^2 N / v_O). The answers between it and the original remove part of
// its lights: modelled as a fraction t of the way, with R_t = 1 + t (R - 1)
// and a change that grows as t^2 (|D|^2 is quadratic in the removed light;
// the slowest plausible growth, so the most hopeful for the answers that
// only more samples would confirm). When max over t of R_t (1 - c t^2) is
// below 1 + timeChaseFraction, no answer in sight is worth more samples:
// the passes stop, and the answers confirmed so far are piloted as always.
// A wrong stop costs a missed speed-up, never a broken bound. Once an
// outlook says removal pays (that maximum above the threshold at the lower
// end of R's interval), later passes skip the check.
bool LscRun::RemovalCannotPay(const ScaleSolution &sol) {
  if (o_.objective != LscObjective::Time || !render_ || outlookPays_ || !sol.withinBounds) return false;
  const int lights = LightsOn(sol.scales, groupLights_);
  if (lights >= R_.lightsBefore) return false;
  if (outlookOriginal_.images.empty()) AddPilotSeeds({}, R_.lightsBefore, 60, 2, &outlookOriginal_);
  auto known = std::find_if(outlookAnswers_.begin(), outlookAnswers_.end(),
                            [&](const auto &a) { return a.first == sol.scales; });
  if (known == outlookAnswers_.end()) {
    PilotSet fresh;
    AddPilotSeeds(sol.scales, lights, 61 + uint64_t(passIndex_), 2, &fresh);
    outlookAnswers_.emplace_back(sol.scales, std::move(fresh));
    known = outlookAnswers_.end() - 1;
  }
  const PilotSet &answer = known->second;
  const std::vector<float> reference = NormalisationReference(GroupImageView(search_, -1).Beauty(), search_.Width(),
                                                              search_.Height());
  auto variance = [&](const PilotSet &p) {  // at the renders' mean spp
    return VarianceOverSeeds(p.images, reference, p.spp / double(p.images.size()));
  };
  const RenderVariance vO = variance(outlookOriginal_), vR = variance(answer);
  const double cO = outlookOriginal_.cost / outlookOriginal_.spp, cR = answer.cost / answer.spp;
  const Speedup s = EqualQualitySpeedup(vO, cO, vR, cR, 0, 0, double(o_.sceneSpp), TimingSd(), 1.96);
  const Speedup withChange = EqualQualitySpeedup(vO, cO, vR, cR, sol.estimateMetrics.relMSE, 0, double(o_.sceneSpp),
                                                 TimingSd(), 1.96);
  const double c = s.value > 0 ? std::clamp(1 - withChange.value / s.value, 0.0, 1.0) : 1.0;
  auto best = [&](double R) {  // max over t in [0, 1] of (1 + t (R - 1)) (1 - c t^2), on a grid
    double m = 0;
    for (int k = 0; k <= 100; ++k) {
      const double t = k / 100.0;
      m = std::max(m, (1 + t * (R - 1)) * (1 - c * t * t));
    }
    return m;
  };
  const double worth = 1 + o_.timeChaseFraction, hope = best(s.value);
  std::ostringstream line;
  line.precision(3);
  line << "LSC outlook: the search's " << lights << " lights " << withChange.value << "x (" << s.value << "x [" << s.low
       << ", " << s.high << "] if it changed nothing; pilots of " << PilotSpp()
       << " spp, 2 seeds); the best answer between it and the original " << hope << "x";
  Log(line.str());
  if (best(s.low) > worth) outlookPays_ = true;
  if (!(hope < worth)) return false;
  std::ostringstream why;
  why.precision(3);
  why << "removing lights does not pay here: the search's answer of " << lights << " lights is predicted "
      << withChange.value << "x at the scene's settings, and no answer between it and the original more than " << hope
      << "x (below " << worth << "x): no more samples";
  R_.stopReason = why.str();
  stoppedByOutlook_ = true;
  return true;
}

// Every answer with its duplicate lights merged (the same image in
// expectation: its change is the unmerged answer's), and the original with
// only its duplicates merged, confirmed with no change: an exact answer the
// confirmation could not have given (each twin's buffer has its own noise).
void LscRun::MergeDuplicates() {
  if (duplicates_.duplicates == 0) return;
  const size_t G = groupLights_.size();
  auto merged = [&](const std::vector<float> &groupScales) {
    const std::vector<float> lightScales = MergeDuplicateScales(duplicates_, LightScalesOf(groupScales));
    std::vector<float> out = groupScales;
    for (size_t g = 0; g < G; ++g)
      if (groupLights_[g].size() == 1) out[g] = lightScales[size_t(groupLights_[g][0])];
    return out;
  };
  std::vector<LscCandidate> answers;
  LscCandidate original = R_.candidates[0];
  original.groupScales = merged(original.groupScales);
  original.lights = LightsOn(original.groupScales, groupLights_);
  original.duplicatesMerged = R_.lightsBefore - original.lights;
  original.change = ChangeEstimate{};
  for (MetricValues *m : {&original.change.estimate, &original.change.upper, &original.change.lower})
    m->hasMask = hasMask_;
  original.confirmed = true;
  answers.push_back(std::move(original));
  for (size_t i = 1; i < R_.candidates.size(); ++i) {
    LscCandidate c = R_.candidates[i];
    const int before = c.lights;
    c.groupScales = merged(c.groupScales);
    c.lights = LightsOn(c.groupScales, groupLights_);
    c.duplicatesMerged = before - c.lights;
    // Two answers may merge into one: the first (most lights) is kept, or
    // the confirmed one.
    auto same = std::find_if(answers.begin(), answers.end(),
                             [&](const LscCandidate &a) { return a.groupScales == c.groupScales; });
    if (same == answers.end()) answers.push_back(std::move(c));
    else if (!same->confirmed && c.confirmed) *same = std::move(c);
  }
  std::stable_sort(answers.begin(), answers.end(),
                   [](const LscCandidate &a, const LscCandidate &b) { return a.lights > b.lights; });
  R_.candidates.resize(1);
  for (LscCandidate &c : answers) R_.candidates.push_back(std::move(c));
}

void LscRun::ChooseByObjective() {
  std::vector<size_t> confirmed;
  for (size_t i = 1; i < R_.candidates.size(); ++i)
    if (R_.candidates[i].confirmed) confirmed.push_back(i);
  R_.chosen = 0;
  if (confirmed.empty()) {
    R_.choiceReason = "no confirmed answer: the original scene";
    return;
  }
  auto fewest = [&]() {
    size_t b = confirmed[0];
    for (size_t i : confirmed)
      if (R_.candidates[i].lights < R_.candidates[b].lights) b = i;
    return b;
  };
  if (o_.objective == LscObjective::Lights || !render_) {
    R_.chosen = int(fewest());
    R_.choiceReason = o_.objective == LscObjective::Lights
                          ? "fewest lights among the confirmed answers"
                          : "fewest lights (no renderer for the time objective's pilot renders)";
    if (o_.objective == LscObjective::Time) R_.warnings.push_back(R_.choiceReason);
    return;
  }
  // Time: pilot renders of the original and of the confirmed answers.
  const int pilotSpp = PilotSpp();
  const std::vector<float> reference = NormalisationReference(GroupImageView(search_, -1).Beauty(), search_.Width(),
                                                              search_.Height());
  std::vector<size_t> piloted = confirmed;
  if (int(piloted.size()) > o_.maxPilots) {
    std::vector<size_t> keep;
    for (int i = 0; i < o_.maxPilots; ++i)
      keep.push_back(piloted[piloted.size() - 1 - size_t(i) * (piloted.size() - 1) / size_t(std::max(1, o_.maxPilots - 1))]);
    std::sort(keep.begin(), keep.end());
    keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
    piloted = keep;
  }
  // Each light set's pilot renders (PilotSet); more seeds narrow their
  // variance. The outlook's renders of the same light sets count: the
  // original's always, an answer's where duplicate merging left its scales
  // as the outlook rendered them.
  std::vector<PilotSet> pilots(R_.candidates.size());
  pilots[0] = outlookOriginal_;
  for (size_t i : piloted)
    for (const auto &[scales, set] : outlookAnswers_)
      if (scales == R_.candidates[i].groupScales) pilots[i] = set;
  auto addSeeds = [&](size_t ci, int count) {
    LscCandidate &c = R_.candidates[ci];
    PilotSet &p = pilots[ci];
    AddPilotSeeds(ci == 0 ? std::vector<float>{} : c.groupScales, c.lights, 100 + ci, count, &p);
    const double n = double(p.images.size());
    const RenderVariance v = VarianceOverSeeds(p.images, reference, p.spp / n);
    c.piloted = true;
    c.pilotSeeds = int(p.images.size());
    c.pilotCpuPerSpp = p.cpu / p.spp;
    c.pilotCostPerSpp = p.cost / p.spp;
    c.pilotVariance = v.perSample;
    return v;
  };
  // The first three seeds in rounds (the original, then each answer, then
  // again), so that a change in the machine's load between renders falls on
  // every light set alike instead of on the cost ratio of two of them (the
  // outlook's, where counted, were rendered in the same alternation). Three,
  // because the variance's standard error is taken over the seeds
  // (equal_quality_time.h: with two, only the pixels' spread is left, which
  // the quasi-random samplers make far too narrow).
  LscCandidate &orig = R_.candidates[0];
  std::vector<RenderVariance> variance(R_.candidates.size());
  auto upTo = [&](size_t ci, int n) { return std::max(0, n - int(pilots[ci].images.size())); };
  for (int round = 1; round <= std::min(kFirstSeeds, o_.maxPilotSeeds); ++round) {
    variance[0] = addSeeds(0, upTo(0, round));
    for (size_t i : piloted) variance[i] = addSeeds(i, upTo(i, round));
  }
  const double timingSd = TimingSd();
  orig.predictedSpeedup = orig.predictedSpeedupLow = orig.predictedSpeedupHigh = 1;
  const double zCI = 1.96;
  auto predict = [&](size_t i) {
    LscCandidate &c = R_.candidates[i];
    const double b2 = c.change.estimate.relMSE;
    const double b2se = std::max(0.0, (c.change.upper.relMSE - c.change.estimate.relMSE) / std::max(1e-9, R_.decisionZ));
    const Speedup s = EqualQualitySpeedup(variance[0], orig.pilotCostPerSpp, variance[i], c.pilotCostPerSpp, b2, b2se,
                                          double(o_.sceneSpp), timingSd, zCI);
    c.predictedSpeedup = s.value;
    c.predictedSpeedupLow = s.low;
    c.predictedSpeedupHigh = s.high;
    std::ostringstream line;
    line.precision(3);
    line << "LSC pilot: " << c.lights << " lights, predicted equal-quality speed-up " << s.value << "x [" << s.low
         << ", " << s.high << "] (" << c.pilotSeeds << " seeds, the original " << orig.pilotSeeds << ")";
    Log(line.str());
  };
  // The answer with the best lower bound of its predicted speed-up, when
  // that bound is above 1 (faster beyond its uncertainty).
  auto best = [&]() {
    size_t bestIdx = 0;
    double bestLow = 1;
    for (size_t i : piloted) {
      const LscCandidate &c = R_.candidates[i];
      if (c.predictedSpeedupLow > bestLow || (bestIdx != 0 && c.predictedSpeedupLow == bestLow &&
                                              c.predictedSpeedup > R_.candidates[bestIdx].predictedSpeedup)) {
        bestLow = c.predictedSpeedupLow;
        bestIdx = i;
      }
    }
    return bestIdx;
  };
  for (size_t i : piloted) predict(i);
  // The first seeds pin the variance of a scene whose error is spread over
  // many pixels and seeds alike; where a few fireflies carry it, or a seed's
  // scramble moves the whole image, its estimate (and the interval) is wide
  // (bench_speedup: watch_extra predicted 6.8x [1.9, 24.9], 2.0x measured on
  // its ground truth). So: more seeds of the original and of
  // the leading answer, two at a time, until that answer's interval is
  // within +-pilotPrecision of its prediction, or maxPilotSeeds. Both sides
  // get seeds, as their variances enter as a ratio. The leading answer is
  // the chosen one, or, while none is confidently faster, the one predicted
  // fastest if that is by more than the precision (a smaller gain is not
  // worth the renders that would resolve it). Seeds cannot narrow the
  // timing noise's share of the interval: where it alone is wider than the
  // precision, no seeds are added.
  // The added seeds cost at most what the LSC's renders cost up to here
  // (buffers and the first pilots): its price at most doubles.
  const double addedBudget = renderCost_;
  double added = 0;
  const double logTol = std::log1p(o_.pilotPrecision);
  const bool timingLimited = zCI * std::sqrt(2.0) * timingSd >= logTol;
  auto imprecise = [&](const LscCandidate &c) {
    return !(c.predictedSpeedupLow > 0) || std::log(c.predictedSpeedupHigh / c.predictedSpeedup) > logTol ||
           std::log(c.predictedSpeedup / c.predictedSpeedupLow) > logTol;
  };
  for (size_t lead = best(); !piloted.empty() && !timingLimited; lead = best()) {
    if (lead == 0) {
      lead = piloted[0];
      for (size_t i : piloted)
        if (R_.candidates[i].predictedSpeedup > R_.candidates[lead].predictedSpeedup) lead = i;
      if (!(R_.candidates[lead].predictedSpeedup > 1 + o_.pilotPrecision)) break;
    }
    const LscCandidate &c = R_.candidates[lead];
    if (!imprecise(c) || c.pilotSeeds + 2 > o_.maxPilotSeeds || orig.pilotSeeds + 2 > o_.maxPilotSeeds) break;
    // Two more seeds of each cost about what its last two did.
    const double pairCost = 2 * (c.pilotCostPerSpp + orig.pilotCostPerSpp) * pilotSpp;
    if (added + pairCost > addedBudget) break;
    const double before = renderCost_;
    for (int round = 0; round < 2; ++round) {
      variance[0] = addSeeds(0, 1);
      variance[lead] = addSeeds(lead, 1);
    }
    added += renderCost_ - before;
    for (size_t i : piloted) predict(i);
  }
  const size_t bestIdx = best();
  if (bestIdx == 0) {
    R_.choiceReason = "no confirmed answer is predicted faster than the original beyond its uncertainty";
    return;
  }
  R_.chosen = int(bestIdx);
  std::ostringstream why;
  why.precision(3);
  why << "the fastest confirmed answer: predicted equal-quality speed-up " << R_.candidates[bestIdx].predictedSpeedup
      << "x [" << R_.candidates[bestIdx].predictedSpeedupLow << ", " << R_.candidates[bestIdx].predictedSpeedupHigh
      << "] (pilots of " << pilotSpp << " spp, " << R_.candidates[bestIdx].pilotSeeds << " seeds)";
  R_.choiceReason = why.str();
}

void LscRun::FillLights() {
  const int G = search_.NumGroups(), L = int(scene_.lights.size());
  const LscCandidate &c = R_.Chosen();
  R_.groupScales = c.groupScales;
  R_.withinBounds = c.confirmed;
  R_.lightScales.assign(size_t(L), 1.f);
  GroupImageView fullView(search_, -1);
  std::vector<double> groupLum(size_t(G), 0.0);
  double totalLum = 0;
  for (int g = 0; g < G; ++g) {
    std::vector<float> img = fullView.Group(g);
    double s = 0;
    for (size_t p = 0; p < img.size(); p += 3) s += Rec709Luminance(img[p], img[p + 1], img[p + 2]);
    groupLum[size_t(g)] = std::max(0.0, s);
    totalLum += groupLum[size_t(g)];
  }
  std::vector<int> groupOf(size_t(L), -1);
  for (int g = 0; g < G; ++g)
    for (int l : groupLights_[size_t(g)]) {
      groupOf[size_t(l)] = g;
      R_.lightScales[size_t(l)] = R_.groupScales[size_t(g)];
    }
  R_.groupsAfter = 0;
  for (int g = 0; g < G; ++g) R_.groupsAfter += R_.groupScales[size_t(g)] != 0;
  const std::vector<LightEditability> &ed = rewriter_.Editability();
  int removed = 0;
  R_.lights.clear();
  for (int l = 0; l < L; ++l) {
    LightReport lr;
    const LightEntity &le = scene_.lights[size_t(l)];
    lr.light = l;
    lr.location = scene_.Location(le.span);
    lr.type = le.type;
    lr.isArea = le.isArea;
    lr.group = groupOf[size_t(l)];
    if (lr.group >= 0) {
      lr.groupName = search_.Groups()[size_t(lr.group)].name;
      double share = totalLum > 0 ? groupLum[size_t(lr.group)] / totalLum : 0;
      lr.contributionShare = share / double(groupLights_[size_t(lr.group)].size());
    }
    lr.scale = R_.lightScales[size_t(l)];
    lr.kept = lr.scale != 0;
    lr.editable = ed[size_t(l)].removable && ed[size_t(l)].scalable;
    lr.note = ed[size_t(l)].reason;
    removed += !lr.kept;
    R_.lights.push_back(lr);
  }
  R_.lightsAfter = L - removed;
  R_.reduced = R_.chosen != 0;
  R_.originalImage = fullView.Beauty();
  R_.reducedImage = fullView.Combine(R_.groupScales);
  // The plain comparison of the chosen answer on the merged search data
  // (noise included): what a viewer of the buffers sees.
  R_.fullMetrics = EvaluateImages(R_.width, R_.height, R_.originalImage.data(), R_.reducedImage.data(), o_.exposure,
                                  mask_, o_.bounds.tileSize);
}

// ---- 4. Rewrite (in memory) ----
void LscRun::Rewrite() {
  const auto t = Clock::now();
  R_.outputPath = o_.inPlace ? (scene_.files.Count() ? scene_.files.Get(0).path : "")
                             : (o_.outputPath.empty() ? DefaultLscOutputPath(scene_) : o_.outputPath);
  // With the time objective an unchanged scene is not written (the original
  // is the answer); with the lights objective it is, as before.
  const bool write = o_.writeScene && scene_.files.Count() > 0 && (R_.reduced || o_.objective == LscObjective::Lights);
  if (write) {
    RewriteOptions ro;
    ro.outputPath = R_.outputPath;
    ro.inPlace = o_.inPlace;
    try {
      rewrite_ = rewriter_.Rewrite(R_.lightScales, ro);
    } catch (const RewriteError &e) {
      throw LscError(e.what());
    }
    haveRewrite_ = true;
    R_.topLevelFiles = rewrite_.topLevelFiles;
    for (const std::string &n : rewrite_.notes) R_.warnings.push_back(n);
  }
  R_.rewriteSeconds = Since(t);
}

// ---- 5. Verify ----
void LscRun::Verify() {
  if (!o_.verify) return;
  if (!R_.reduced) {
    R_.verifyMessage = "verification skipped: the answer is the original scene";
    return;
  }
  if (!render_) {
    R_.verifyMessage = "verification skipped: no renderer available";
    return;
  }
  const auto t = Clock::now();
  // The rewritten scene, parsed from its text (not yet written).
  const SceneDescription *reduced = &scene_;
  std::vector<float> scales;
  if (haveRewrite_) {
    ParseOptions po;
    for (const RewrittenFile &f : rewrite_.files) po.fileOverrides[f.path] = f.text;
    try {
      reducedScene_ = ParseFiles(rewrite_.topLevelFiles.empty() ? std::vector<std::string>{R_.outputPath}
                                                                : rewrite_.topLevelFiles,
                                 po);
    } catch (const std::exception &e) {
      throw LscError(std::string("verification: the rewritten scene does not parse: ") + e.what());
    }
    reduced = reducedScene_.get();
  } else {
    scales = R_.lightScales;
    R_.warnings.push_back("verification rendered the original scene with the scales (no rewritten file)");
  }
  // At the scene's own settings, but with two samples at least (one
  // sample per pixel leaves a half-sample set empty).
  const int verifySpp = o_.sceneSpp < 2 ? 2 : 0;
  LscRenderRequest rr;
  rr.scene = reduced;
  rr.lightScales = scales;
  rr.spp = verifySpp;
  rr.title = "LSC verification: reduced scene";
  LscRenderRequest orq;
  orq.scene = &scene_;
  orq.spp = verifySpp;
  orq.title = "LSC verification: original scene";
  // Renders of each with different seeds: the measured variance is the
  // spread over the seeds (equal_quality_time.h). The beauty and the cost
  // of each are kept; the first render of each also serves the change
  // estimate below.
  std::vector<std::vector<float>> imagesR, imagesO;
  double sumCpuR = 0, sumCpuO = 0;
  auto addPair = [&](LscRender *keepR, LscRender *keepO) {  // one more of each, the reduced scene first
    rr.seed = RenderSeed(0) + uint64_t(imagesR.size()) * 0x10000;
    orq.seed = RenderSeed(1) + uint64_t(imagesO.size()) * 0x10000;
    LscRender a = render_(rr), b = render_(orq);
    if (a.image.NumPixels() != search_.NumPixels() || b.image.NumPixels() != search_.NumPixels())
      throw LscError("verification renders have another resolution than the buffers");
    imagesR.push_back(GroupImageView(a.image, -1).Beauty());
    imagesO.push_back(GroupImageView(b.image, -1).Beauty());
    sumCpuR += a.cpuSeconds;
    sumCpuO += b.cpuSeconds;
    const double cost = a.cpuSeconds + b.cpuSeconds;
    R_.renderCpuSeconds += cost;
    renderCost_ += Cost(a) + Cost(b);
    if (keepR) *keepR = std::move(a);
    if (keepO) *keepO = std::move(b);
    return cost;
  };
  LscRender rv, ov;
  double firstRoundCost = addPair(&rv, &ov);
  const int firstSeeds = std::max(2, std::min(kFirstSeeds, o_.maxPilotSeeds));
  for (int k = 1; k < firstSeeds; ++k) firstRoundCost += addPair(nullptr, nullptr);
  R_.verified = true;
  const std::vector<float> ref = GroupImageView(search_, -1).Beauty();
  const std::vector<float> norm = NormalisationReference(ref, search_.Width(), search_.Height());
  const double spO = double(std::max<int64_t>(1, ov.image.samplesPerPixel)),
               spR = double(std::max<int64_t>(1, rv.image.samplesPerPixel));
  // The change estimate below takes the first render of each only: merged
  // with the second, the reduced scene's halves were so much less noisy than
  // the search data's that the original's heavy-tailed noise (light through
  // a gap, seen by few samples) looked like a confident change in the p99's
  // lower bound (a false verification failure on the truth scene "hidden").
  const std::vector<float> ri = GroupImageView(rv.image, -1).Beauty(), oi = GroupImageView(ov.image, -1).Beauty();
  R_.verifyPlain = EvaluateImages(R_.width, R_.height, oi.data(), ri.data(), o_.exposure, mask_, o_.bounds.tileSize);
  const double z = NormalQuantile(1 - (1 - o_.confidence) / ActiveBounds());
  if (rv.image.NumHalves() >= 2 && search_.NumHalves() >= 2 && HalvesHaveSamples(rv.image) &&
      HalvesHaveSamples(ov.image)) {
    // The change the rewritten scene makes: its halves against the search
    // data's halves (independent renders of the original), around the
    // search data's target.
    R_.verifyChange = EstimateChange(R_.width, R_.height, ref, GroupImageView(rv.image, 0).Beauty(),
                                     GroupImageView(rv.image, 1).Beauty(), GroupImageView(search_, 0).Beauty(),
                                     GroupImageView(search_, 1).Beauty(), z, o_.exposure, mask_, o_.bounds.tileSize,
                                     o_.estimator);
    // Fails only when confidently outside: the lower bound of a metric above
    // its bound. (Its upper bound may be above a bound when the renders are
    // noisier than the confirmation data; the decision was made there.)
    MetricValues lower = R_.verifyChange.lower;
    R_.verifyPassed = lower.Within(o_.bounds);
  } else {
    R_.verifyChange.estimate = R_.verifyChange.upper = R_.verifyChange.lower = R_.verifyPlain;
    R_.verifyPassed = true;
    R_.warnings.push_back("verification renders have one half-sample set: no verdict on the change");
  }
  // The measured equal-quality speed-up. A few seeds leave it imprecise
  // (the demo: a variance ratio of 2.1 from two seeds, 2.7 from 12; the
  // seed-to-seed spread of a quasi-random sampler's variance is what its
  // standard error measures, equal_quality_time.h): pairs of seeds are
  // added, as for the pilots, until the variances' share of the interval is
  // within +-verifyPrecision (the timing's share is not narrowed by seeds),
  // maxPilotSeeds, or added renders costing more than the first
  // kFirstSeeds pairs did. The precision is finer than the pilots' so
  // that a prediction can be told from its measurement.
  R_.reducedBias2 = R_.verifyChange.estimate.relMSE;
  const double timingSd = CpuTimingSd();
  const double b2se = std::max(0.0, (R_.verifyChange.upper.relMSE - R_.verifyChange.estimate.relMSE) / std::max(1e-9, z));
  // The interval of the variances alone (without the timing's and the
  // change's noise, which come from elsewhere): what more seeds narrow.
  Speedup fromVariance;
  auto measure = [&]() {
    const double n = double(imagesO.size());
    const RenderVariance vO = VarianceOverSeeds(imagesO, norm, spO), vR = VarianceOverSeeds(imagesR, norm, spR);
    R_.originalRenderSeconds = sumCpuO / n;
    R_.reducedRenderSeconds = sumCpuR / n;
    R_.originalVariance = vO.perSample;
    R_.reducedVariance = vR.perSample;
    R_.verifySeeds = int(imagesO.size());
    const double cO = R_.originalRenderSeconds / spO, cR = R_.reducedRenderSeconds / spR;
    fromVariance = EqualQualitySpeedup(vO, cO, vR, cR, R_.reducedBias2, 0, spO, 0, 1.96);
    return EqualQualitySpeedup(vO, cO, vR, cR, R_.reducedBias2, b2se, spO, timingSd, 1.96);
  };
  Speedup s = measure();
  const double logTol = std::log1p(o_.verifyPrecision);
  // A round of two more pairs costs about 2 / firstSeeds of the first.
  const double roundCost = firstRoundCost * 2 / firstSeeds, addedBudget = firstRoundCost;
  double added = 0;
  while (fromVariance.low > 0 && R_.verifySeeds + 2 <= o_.maxPilotSeeds &&
         (std::log(fromVariance.high / fromVariance.value) > logTol ||
          std::log(fromVariance.value / fromVariance.low) > logTol) &&
         added + roundCost <= addedBudget) {
    added += addPair(nullptr, nullptr);
    added += addPair(nullptr, nullptr);
    s = measure();
  }
  R_.measuredSpeedup = s.value;
  R_.measuredSpeedupLow = s.low;
  R_.measuredSpeedupHigh = s.high;
  std::ostringstream m;
  m.precision(4);
  m << (R_.verifyPassed ? "verification passed" : "VERIFICATION FAILED")
    << ": the rewritten scene's change against the original (independent renders, noise-aware): "
    << FormatMetrics(R_.verifyChange.estimate, o_.bounds) << "; lower confidence bounds "
    << FormatMetrics(R_.verifyChange.lower, o_.bounds);
  if (!R_.verifyPassed) m << ": confidently outside the bounds (" << R_.verifyChange.lower.Violations(o_.bounds) << ")";
  R_.verifyMessage = m.str();
  R_.verifySeconds = Since(t);
}

// ---- 6. Report ----
void LscRun::Report() {
  std::string base = o_.reportBasePath;
  if (base.empty()) {
    fs::path p(R_.outputPath);
    base = (p.parent_path() / p.stem()).string() + (o_.inPlace ? ".lsc" : "");
  }
  // Names the scene chose: every file new, or none written.
  const bool newOnly = !o_.replaceExisting;
  auto requireNew = [&](const std::string &f) {
    std::error_code ec;
    if (newOnly && fs::exists(fs::symlink_status(f, ec)))
      throw LscError(f + ": exists; not replacing it: the LSC's output names come from the scene, which may not "
                         "replace files (nothing was written; --lsc-out or --lsc-overwrite on the command line "
                         "replaces it)");
  };
  if (o_.writeReport) requireNew(base + ".json"), requireNew(base + ".html");
  if (haveRewrite_) {
    RewriteResult out = rewrite_;
    if (R_.verified && !R_.verifyPassed && !o_.inPlace) {
      // A rejected answer never goes under the output name.
      R_.rejected = true;
      RewriteOptions ro;
      ro.outputPath = RejectedOutputPath(R_.outputPath);
      ro.includeSuffix = ".lsc-rejected";
      out = rewriter_.Rewrite(R_.lightScales, ro);
      R_.warnings.push_back("verification failed: the answer is written as " + ro.outputPath +
                            " for inspection, not under the output name");
    } else if (R_.verified && !R_.verifyPassed && o_.inPlace) {
      R_.rejected = true;
      out.files.clear();
      R_.warnings.push_back("verification failed: the scene files were not changed (in-place mode)");
    }
    try {
      for (const RewrittenFile &f : out.files) requireNew(f.path);
      if (!out.files.empty()) SceneRewriter::Write(out, newOnly);
    } catch (const RewriteError &e) {
      throw LscError(e.what());
    }
    for (const RewrittenFile &f : out.files) R_.writtenFiles.push_back(f.path);
    if (R_.rejected) R_.topLevelFiles.clear();
  }
  if (o_.writeReport) {
    R_.reportJsonPath = base + ".json";
    R_.reportHtmlPath = base + ".html";
    R_.totalSeconds = Since(t0_);
    std::string err;
    LscReportViewer viewer;  // the light mixer's viewer over the search data
    viewer.scene = &scene_;
    viewer.buffers = &search_;
    viewer.maxMiB = o_.reportViewerMiB;
    if (!WriteLscReport(R_, R_.reportJsonPath, R_.reportHtmlPath, &err, newOnly, &viewer))
      throw LscError("LSC report: " + err);
    if (!viewer.note.empty()) Log(viewer.note);
    R_.writtenFiles.push_back(R_.reportJsonPath);
    R_.writtenFiles.push_back(R_.reportHtmlPath);
  }
}

}  // namespace

LscResult LightSourceCleaner::Run(const SceneDescription &scene, const LscRenderer &render) const {
  return RunImpl(scene, nullptr, render);
}

LscResult LightSourceCleaner::Run(const SceneDescription &scene, const LightGroupImage &buffers,
                                  const LscRenderer &render) const {
  return RunImpl(scene, &buffers, render);
}

LscResult LightSourceCleaner::RunImpl(const SceneDescription &scene, const LightGroupImage *buffers,
                                      const LscRenderer &render) const {
  LscRun run(options_, scene, render);
  run.Problem(buffers);
  run.Decide();
  run.Rewrite();
  run.Verify();
  run.Report();
  return run.Take();
}

}  // namespace lsc
