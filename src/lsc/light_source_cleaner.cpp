#include "lsc/light_source_cleaner.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "image/image_io.h"
#include "lsc/report.h"
#include "lsc/scene_rewriter.h"
#include "parser/parser.h"
#include "scene/light_groups.h"

namespace lsc {

namespace fs = std::filesystem;

namespace {
double Since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// The two half-sample estimates of the change from y to x, placed around the
// target t: t + (x_h - y_h) for h = 0, 1 (PerceptualMetrics::EvaluateCross's
// candidates).
struct HalfChanges {
  std::vector<float> a, b;
};
HalfChanges ChangesAround(const std::vector<float> &t, const LightGroupImage &x, const LightGroupImage &y) {
  HalfChanges c{GroupImageView(x, 0).Beauty(), GroupImageView(x, 1).Beauty()};
  const std::vector<float> yA = GroupImageView(y, 0).Beauty(), yB = GroupImageView(y, 1).Beauty();
  for (size_t i = 0; i < t.size(); ++i) {
    c.a[i] = t[i] + (c.a[i] - yA[i]);
    c.b[i] = t[i] + (c.b[i] - yB[i]);
  }
  return c;
}
}  // namespace

std::string DefaultLscOutputPath(const SceneDescription &scene) {
  if (scene.files.Count() == 0) return "scene.lsc.pbrt";
  fs::path p(scene.files.Get(0).path);
  if (p.empty() || p == "-") return "scene.lsc.pbrt";
  return (p.parent_path() / (p.stem().string() + ".lsc.pbrt")).string();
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

LscResult LightSourceCleaner::Run(const SceneDescription &scene, const LightGroupImage &buffers,
                                  const RenderCallback &render) const {
  auto t0 = std::chrono::steady_clock::now();
  const LscOptions &o = options_;
  LscResult R;
  R.optimizer = o.optimizer;
  R.exposure = o.exposure;
  R.bounds = o.bounds;
  if (o.optimizer != "sparse" && o.optimizer != "ga")
    throw LscError("unknown LSC optimizer '" + o.optimizer + "' (expected sparse or ga)");
  try {
    o.bounds.Validate();
  } catch (const std::invalid_argument &e) {
    throw LscError(e.what());
  }
  if (!(o.exposure > 0) || !std::isfinite(o.exposure)) throw LscError("LSC exposure must be > 0");
  if (buffers.NumPixels() <= 0) throw LscError("light-group buffers are empty (0 pixels)");
  if (buffers.NumHalves() < 1) throw LscError("light-group buffers have no sample set");
  CheckBuffersFinite(buffers);
  std::vector<std::vector<int>> groupLights = CheckBuffersMatchScene(scene, buffers);

  const int G = buffers.NumGroups(), L = int(scene.lights.size());
  SceneRewriter rewriter(scene);
  const std::vector<LightEditability> &ed = rewriter.Editability();

  ScaleProblem P;
  P.buffers = &buffers;
  P.bounds = o.bounds;
  P.exposure = o.exposure;
  P.fixedGroups.assign(size_t(G), false);
  for (int g = 0; g < G; ++g) {
    if (groupLights[size_t(g)].empty()) P.fixedGroups[size_t(g)] = true;
    for (int l : groupLights[size_t(g)])
      if (!ed[size_t(l)].removable || !ed[size_t(l)].scalable) P.fixedGroups[size_t(g)] = true;
  }
  if (!o.maskPath.empty()) {
    Image m;
    std::string err;
    if (!ReadImage(o.maskPath, &m, &err, false)) throw LscError("LSC mask: " + err);
    if (m.width != buffers.Width() || m.height != buffers.Height())
      throw LscError("LSC mask " + o.maskPath + " is " + std::to_string(m.width) + "x" + std::to_string(m.height) +
                     ", the buffers are " + std::to_string(buffers.Width()) + "x" + std::to_string(buffers.Height()));
    P.mask.resize(size_t(m.width) * size_t(m.height));
    for (size_t p = 0; p < P.mask.size(); ++p) {
      float w = m.pixels[p * size_t(m.channels)];
      P.mask[p] = std::isfinite(w) && w > 0 ? w : 0.f;
    }
  }

  // ---- optimise ----
  auto tOpt = std::chrono::steady_clock::now();
  ScaleSolution sol;
  if (o.optimizer == "ga") {
    GeneticOptions go = o.ga;
    if (o.progress) go.progress = o.progress;
    sol = GeneticScaleOptimizer(go).Solve(P);
  } else {
    SparseSolverOptions so = o.sparse;
    if (o.progress) so.progress = o.progress;
    sol = SparseScaleSolver(so).Solve(P);
  }
  R.optimizeSeconds = Since(tOpt);
  R.groupScales = sol.scales;
  R.withinBounds = sol.withinBounds;
  R.checkMetrics = sol.checkMetrics;
  R.fullMetrics = sol.fullMetrics;
  R.trace = sol.trace;
  R.essentialGroups = sol.essentialGroups;
  R.optimizerNotes = sol.notes;
  if (!sol.withinBounds && o.optimizer == "ga") {
    // The GA decides by its own (thesis) threshold; its answer is kept as
    // the thesis would, and the perceptual bounds are reported.
    R.warnings.push_back("the GA's answer (within its own threshold) exceeds the perceptual bounds: " +
                         sol.checkMetrics.Violations(o.bounds));
  } else if (!sol.withinBounds) {
    // Never hand out a scene outside the bounds: fall back to the original.
    R.warnings.push_back("the optimizer's answer fails the bounds (" + sol.checkMetrics.Violations(o.bounds) + " / " +
                         sol.fullMetrics.Violations(o.bounds) + "); keeping every light");
    R.groupScales.assign(size_t(G), 1.f);
    BoundsChecker ck(P);
    BoundsChecker::Result r = ck.Check(R.groupScales, false);
    R.checkMetrics = r.check;
    R.fullMetrics = r.full;
    R.withinBounds = r.within;
  }

  // Metrics on the fit half and the noise floor.
  GroupImageView fitView(buffers, P.FitHalf()), fullView(buffers, -1);
  {
    std::vector<float> t = fitView.Beauty(), c = fitView.Combine(R.groupScales);
    R.fitMetrics = EvaluateImages(buffers.Width(), buffers.Height(), t.data(), c.data(), o.exposure, P.mask,
                                  o.bounds.tileSize);
  }
  if (buffers.NumHalves() >= 2) {
    GroupImageView a(buffers, 0), b(buffers, 1);
    std::vector<float> ia = a.Beauty(), ib = b.Beauty();
    R.noiseFloor = EvaluateImages(buffers.Width(), buffers.Height(), ia.data(), ib.data(), o.exposure, P.mask,
                                  o.bounds.tileSize);
    R.hasNoiseFloor = true;
    const Bounds &b0 = o.bounds;
    bool tooNoisy = (b0.useMeanDeltaE && R.noiseFloor.meanDeltaE > 0.5 * b0.maxMeanDeltaE) ||
                    (b0.useP99DeltaE && R.noiseFloor.p99DeltaE > 0.5 * b0.maxP99DeltaE) ||
                    (b0.useRelL1 && R.noiseFloor.relL1 > 0.5 * b0.maxRelL1);
    if (tooNoisy) {
      std::ostringstream w;
      w << "spp too low for the bounds to be meaningful: the two half-sample images differ by mean deltaE "
        << R.noiseFloor.meanDeltaE << ", p99 " << R.noiseFloor.p99DeltaE << ", relL1 " << R.noiseFloor.relL1
        << " (more than half of a bound); render with more samples";
      R.warnings.push_back(w.str());
    }
  } else {
    R.warnings.push_back("buffers have a single sample set: fit and check use the same noisy image (no noise floor)");
  }
  R.width = buffers.Width();
  R.height = buffers.Height();
  R.originalImage = fullView.Beauty();
  R.reducedImage = fullView.Combine(R.groupScales);

  // ---- per light ----
  R.lightScales.assign(size_t(L), 1.f);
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
    for (int l : groupLights[size_t(g)]) {
      groupOf[size_t(l)] = g;
      R.lightScales[size_t(l)] = R.groupScales[size_t(g)];
    }
  R.lightsBefore = L;
  R.groupsBefore = G;
  for (int g = 0; g < G; ++g) R.groupsAfter += R.groupScales[size_t(g)] != 0;
  int removed = 0;
  double removedShare = 0;
  for (int l = 0; l < L; ++l) {
    LightReport lr;
    const LightEntity &le = scene.lights[size_t(l)];
    lr.light = l;
    lr.location = scene.Location(le.span);
    lr.type = le.type;
    lr.isArea = le.isArea;
    lr.group = groupOf[size_t(l)];
    if (lr.group >= 0) {
      lr.groupName = buffers.Groups()[size_t(lr.group)].name;
      double share = totalLum > 0 ? groupLum[size_t(lr.group)] / totalLum : 0;
      lr.contributionShare = share / double(groupLights[size_t(lr.group)].size());
    }
    lr.scale = R.lightScales[size_t(l)];
    lr.kept = lr.scale != 0;
    lr.editable = ed[size_t(l)].removable && ed[size_t(l)].scalable;
    lr.note = ed[size_t(l)].reason;
    if (!lr.kept) {
      ++removed;
      removedShare += lr.contributionShare;
    }
    R.lights.push_back(lr);
  }
  R.lightsAfter = L - removed;
  R.estimatedSavingUniform = L ? double(removed) / L : 0;
  R.estimatedSavingPower = removedShare;

  // ---- rewrite ----
  auto tRw = std::chrono::steady_clock::now();
  R.outputPath = o.inPlace ? (scene.files.Count() ? scene.files.Get(0).path : "")
                           : (o.outputPath.empty() ? DefaultLscOutputPath(scene) : o.outputPath);
  bool written = false;
  if (o.writeScene && scene.files.Count() > 0) {
    RewriteOptions ro;
    ro.outputPath = R.outputPath;
    ro.inPlace = o.inPlace;
    try {
      RewriteResult rr = rewriter.Rewrite(R.lightScales, ro);
      SceneRewriter::Write(rr);
      for (const RewrittenFile &f : rr.files) R.writtenFiles.push_back(f.path);
      R.topLevelFiles = rr.topLevelFiles;
      for (const std::string &n : rr.notes) R.warnings.push_back(n);
      written = true;
    } catch (const RewriteError &e) {
      throw LscError(e.what());
    }
  }
  R.rewriteSeconds = Since(tRw);

  // ---- verify ----
  if (o.verify && render) {
    auto tV = std::chrono::steady_clock::now();
    std::unique_ptr<SceneDescription> reduced;
    VerifyRender rv;
    if (written) {
      try {
        reduced = ParseFiles(R.topLevelFiles.empty() ? std::vector<std::string>{R.outputPath} : R.topLevelFiles);
      } catch (const std::exception &e) {
        throw LscError(std::string("verification: the rewritten scene does not parse: ") + e.what());
      }
      rv = render(*reduced, {}, o.verifySeed);
    } else {
      rv = render(scene, R.lightScales, o.verifySeed);
      R.warnings.push_back("verification rendered the original scene with the scales (no rewritten file)");
    }
    VerifyRender ov = render(scene, {}, o.verifySeed + 1);
    if (rv.image.NumPixels() != buffers.NumPixels() || ov.image.NumPixels() != buffers.NumPixels())
      throw LscError("verification renders have another resolution than the buffers");
    std::vector<float> ri = GroupImageView(rv.image, -1).Beauty(), oi = GroupImageView(ov.image, -1).Beauty();
    PerceptualMetrics verifyMetrics(R.width, R.height, oi.data(), o.exposure, P.mask, o.bounds.tileSize);
    R.verifyMetrics = verifyMetrics.Evaluate(ri.data());
    R.verifyNoiseFloor =
        EvaluateImages(R.width, R.height, R.originalImage.data(), oi.data(), o.exposure, P.mask, o.bounds.tileSize);
    R.verified = true;
    if (rv.image.NumHalves() >= 2 && ov.image.NumHalves() >= 2) {
      // Both renders carry two half-sample sets: D_h = reduced_h - original_h
      // are two independent estimates of the true change, judged by the same
      // noise-aware estimator as the optimizer's check (scale_problem.h), so
      // the verdict does not depend on how noisy the renders are.
      const HalfChanges change = ChangesAround(oi, rv.image, ov.image);
      PerceptualMetrics::CrossScratch scratch;
      R.verifyCheckMetrics =
          verifyMetrics.EvaluateCross(change.a.data(), change.b.data(), BoundsChecker::kNoiseWindowRadius, &scratch);
      R.verifyNoiseAware = true;
      if (buffers.NumHalves() >= 2) {
        // The estimator's own floor: the same statistic for two independent
        // renders of the ORIGINAL (the buffers and the verification render),
        // whose true change is zero. Pure noise gives it small positive
        // values (the positive part of zero-mean products), more the noisier
        // the renders; a change counts only beyond that.
        const HalfChanges none = ChangesAround(oi, ov.image, buffers);
        R.verifyCheckFloor =
            verifyMetrics.EvaluateCross(none.a.data(), none.b.data(), BoundsChecker::kNoiseWindowRadius, &scratch);
        R.verifyPassed = R.verifyCheckMetrics.WithinWithSlack(o.bounds, R.verifyCheckFloor);
      } else {
        R.verifyPassed = R.verifyCheckMetrics.Within(o.bounds);
      }
    } else {
      R.verifyPassed = R.verifyMetrics.WithinWithSlack(o.bounds, R.verifyNoiseFloor);
    }
    R.originalRenderSeconds = ov.seconds;
    R.reducedRenderSeconds = rv.seconds;
    R.measuredSaving = ov.seconds > 0 ? 1.0 - rv.seconds / ov.seconds : 0;
    std::ostringstream m;
    m << (R.verifyPassed ? "verification passed" : "VERIFICATION FAILED") << ": independent renders differ by mean deltaE "
      << R.verifyMetrics.meanDeltaE << ", p99 " << R.verifyMetrics.p99DeltaE << ", relL1 " << R.verifyMetrics.relL1
      << " (noise floor " << R.verifyNoiseFloor.meanDeltaE << " / " << R.verifyNoiseFloor.p99DeltaE << " / "
      << R.verifyNoiseFloor.relL1 << ")";
    if (R.verifyNoiseAware)
      m << "; estimated true change (noise-aware, from the renders' half-sample sets): mean deltaE "
        << R.verifyCheckMetrics.meanDeltaE << ", p99 " << R.verifyCheckMetrics.p99DeltaE << ", relL1 "
        << R.verifyCheckMetrics.relL1 << " (its floor, two renders of the original: " << R.verifyCheckFloor.meanDeltaE
        << " / " << R.verifyCheckFloor.p99DeltaE << " / " << R.verifyCheckFloor.relL1 << ")";
    if (!R.verifyPassed)
      m << ": the bounds fail beyond the noise: "
        << (R.verifyNoiseAware ? R.verifyCheckMetrics : R.verifyMetrics).Violations(o.bounds);
    R.verifyMessage = m.str();
    R.verifySeconds = Since(tV);
  } else if (o.verify) {
    R.verifyMessage = "verification skipped: no renderer available";
  }

  R.totalSeconds = Since(t0);
  // ---- report ----
  if (o.writeReport) {
    std::string base = o.reportBasePath;
    if (base.empty()) {
      fs::path p(R.outputPath);
      base = (p.parent_path() / p.stem()).string() + (o.inPlace ? ".lsc" : "");
    }
    R.reportJsonPath = base + ".json";
    R.reportHtmlPath = base + ".html";
    std::string err;
    if (!WriteLscReport(R, R.reportJsonPath, R.reportHtmlPath, &err)) throw LscError("LSC report: " + err);
    R.writtenFiles.push_back(R.reportJsonPath);
    R.writtenFiles.push_back(R.reportHtmlPath);
  }
  return R;
}

}  // namespace lsc
