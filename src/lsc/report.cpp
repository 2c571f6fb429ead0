#include "lsc/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "image/png_io.h"
#include "lsc/light_source_cleaner.h"
#include "lsc/metric_table.h"
#include "lsc/metrics.h"
#include "lsc/mixer_page.h"
#include "util/atomic_file.h"

namespace lsc {

namespace fs = std::filesystem;

std::string Base64Encode(const std::vector<unsigned char> &in) {
  static const char *tbl = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((in.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    uint32_t v = (uint32_t(in[i]) << 16) | (uint32_t(in[i + 1]) << 8) | in[i + 2];
    out += tbl[(v >> 18) & 63]; out += tbl[(v >> 12) & 63]; out += tbl[(v >> 6) & 63]; out += tbl[v & 63];
  }
  if (i + 1 == in.size()) {
    uint32_t v = uint32_t(in[i]) << 16;
    out += tbl[(v >> 18) & 63]; out += tbl[(v >> 12) & 63]; out += "==";
  } else if (i + 2 == in.size()) {
    uint32_t v = (uint32_t(in[i]) << 16) | (uint32_t(in[i + 1]) << 8);
    out += tbl[(v >> 18) & 63]; out += tbl[(v >> 12) & 63]; out += tbl[(v >> 6) & 63]; out += '=';
  }
  return out;
}

std::vector<unsigned char> EncodePng(int width, int height, const std::vector<unsigned char> &rgb) {
  if (width <= 0 || height <= 0 || rgb.size() != size_t(width) * size_t(height) * 3) return {};
  return EncodePngBytes(width, height, 3, rgb.data(), nullptr);
}

std::vector<unsigned char> ToDisplayBytes(const std::vector<float> &rgb, float exposure) {
  std::vector<unsigned char> out(rgb.size());
  for (size_t i = 0; i < rgb.size(); ++i) {
    float v = rgb[i] * exposure;
    v = std::isfinite(v) ? std::min(1.f, std::max(0.f, v)) : 0.f;
    out[i] = (unsigned char)std::lround(255.f * SrgbEncode(v));
  }
  return out;
}

std::vector<unsigned char> DeltaEHeatMap(const std::vector<float> &t, const std::vector<float> &c, float exposure,
                                         float maxDeltaE) {
  std::vector<unsigned char> out(t.size());
  auto cl = [&](float v) {
    v *= exposure;
    return std::isfinite(v) ? std::min(1.f, std::max(0.f, v)) : 0.f;
  };
  for (size_t p = 0; p + 2 < t.size(); p += 3) {
    Lab a = LinearSrgbToLab(cl(t[p]), cl(t[p + 1]), cl(t[p + 2]));
    Lab b = LinearSrgbToLab(cl(c[p]), cl(c[p + 1]), cl(c[p + 2]));
    float x = std::min(1.f, DeltaE76(a, b) / std::max(1e-6f, maxDeltaE));
    // black -> red -> yellow -> white
    float r = std::min(1.f, 3 * x), g = std::min(1.f, std::max(0.f, 3 * x - 1)), bl = std::max(0.f, 3 * x - 2);
    out[p] = (unsigned char)std::lround(255 * r);
    out[p + 1] = (unsigned char)std::lround(255 * g);
    out[p + 2] = (unsigned char)std::lround(255 * bl);
  }
  return out;
}

namespace {

std::string Esc(const std::string &s, bool html) {
  std::string o;
  for (char ch : s) {
    unsigned char c = (unsigned char)ch;
    if (html) {
      if (c == '<') o += "&lt;";
      else if (c == '>') o += "&gt;";
      else if (c == '&') o += "&amp;";
      else if (c == '"') o += "&quot;";
      else o += ch;
    } else {
      if (c == '"') o += "\\\"";
      else if (c == '\\') o += "\\\\";
      else if (c == '\n') o += "\\n";
      else if (c == '\t') o += "\\t";
      else if (c < 0x20) {
        char b[8];
        std::snprintf(b, sizeof(b), "\\u%04x", c);
        o += b;
      } else o += ch;
    }
  }
  return o;
}
std::string J(const std::string &s) {
  std::string q(1, '"');
  q += Esc(s, false);
  q += '"';
  return q;
}
std::string N(double v) {
  if (!std::isfinite(v) || std::fabs(v) >= 1e300) return "null";
  char b[32];
  std::snprintf(b, sizeof(b), "%.9g", v);
  return b;
}
std::string F(double v, int prec = 4) {
  if (!std::isfinite(v) || std::fabs(v) >= 1e300) return "&infin;";
  char b[32];
  std::snprintf(b, sizeof(b), "%.*f", prec, v);
  return b;
}

std::string MetricsJson(const MetricValues &m) {
  std::ostringstream o;
  o << "{";
  bool first = true;
  for (const MetricSpec &spec : MetricTable()) {
    if (!spec.always && !m.hasMask) continue;
    o << (first ? "" : ", ") << "\"" << spec.key << "\": " << N(m.*spec.value);
    first = false;
  }
  o << ", \"maxDeltaE\": " << N(m.maxDeltaE);
  if (m.hasMask) o << ", \"maskMeanDeltaE\": " << N(m.maskMeanDeltaE);
  o << "}";
  return o.str();
}

std::string ChangeJson(const ChangeEstimate &c) {
  return "{\"estimate\": " + MetricsJson(c.estimate) + ", \"upper\": " + MetricsJson(c.upper) +
         ", \"lower\": " + MetricsJson(c.lower) + "}";
}

const char *ObjectiveName(LscObjective o) { return o == LscObjective::Time ? "time" : "lights"; }

}  // namespace

std::string LscAnswerPresetName(const LscResult &r) {
  std::string name = "LSC answer (";
  name += std::to_string(r.lightsAfter);
  name += " of ";
  name += std::to_string(r.lightsBefore);
  name += r.reduced ? " lights)" : " lights: the original)";
  return name;
}

void PrepareLscReportViewer(const LscResult &r, LscReportViewer *v) {
  v->prepared = true;
  v->html.clear();
  v->bytes = 0;
  v->note.clear();
  if (!v->scene || !v->buffers || v->maxMiB <= 0) return;
  try {
    const LightGroupImage &b = *v->buffers;
    if (r.groupScales.size() != size_t(b.NumGroups())) {
      v->note = "the report's interactive viewer is left out: the answer's scales do not match the buffers' groups";
      return;
    }
    MixerPageInput in;
    in.scenePath = v->scene->files.Count() ? v->scene->files.Get(0).path : std::string("-");
    in.title = fs::path(in.scenePath).filename().string();
    in.width = b.Width();
    in.height = b.Height();
    in.groups = MixerGroupsFor(*v->scene, b);
    in.buffers = &b;
    in.presets.push_back({LscAnswerPresetName(r), r.groupScales});
    in.initialPreset = in.presets[0].name;
    in.exposure = r.exposure;
    in.bounds = r.bounds;
    MixerPageOptions o;
    o.embedded = true;
    // The cap is on the file's bytes: base64 makes 4 of every 3.
    const double cap = v->maxMiB * 1048576.0;
    o.maxDataBytes = std::max<size_t>(1, size_t(cap * 0.75));
    MixerPageStats st;
    v->html = MixerViewerHtml(in, "<b>Light mixer</b>", o, &st);
    if (st.overLimit) {
      std::ostringstream why;
      why.precision(3);
      why << "the report's interactive viewer is left out: the buffers' pixel data (sparse half floats, base64) "
             "exceed its cap of "
          << v->maxMiB << " MiB after " << st.encodedGroups << " of " << b.NumGroups()
          << " groups (--lsc-report-viewer MiB raises it, 0 turns it off); lsc-pbrt --mixer --lsc-buffers "
             "FILE.exr writes the same viewer as a page of its own";
      v->note = why.str();
      v->html.clear();
      return;
    }
    v->bytes = v->html.size();
  } catch (const std::exception &e) {
    v->html.clear();
    v->note = std::string("the report's interactive viewer is left out: ") + e.what();
  }
}

std::string LscReportJson(const LscResult &r, const LscReportViewer *viewer) {
  std::ostringstream o;
  const Bounds &b = r.bounds;
  o << "{\n  \"format\": \"lsc-report-2\",\n  \"optimizer\": " << J(r.optimizer)
    << ", \"objective\": " << J(ObjectiveName(r.objective))
    << ", \"cost\": " << J(r.cost == LscCost::Rays ? "rays" : "cpu") << ",\n";
  o << "  \"output\": " << J(r.outputPath) << ", \"reduced\": " << (r.reduced ? "true" : "false")
    << ", \"rejected\": " << (r.rejected ? "true" : "false") << ",\n";
  o << "  \"lightsBefore\": " << r.lightsBefore << ", \"lightsAfter\": " << r.lightsAfter
    << ", \"groupsBefore\": " << r.groupsBefore << ", \"groupsAfter\": " << r.groupsAfter
    << ", \"duplicateLights\": " << r.duplicateLights << ",\n";
  o << "  \"withinBounds\": " << (r.withinBounds ? "true" : "false") << ",\n";
  o << "  \"bounds\": {\"exposure\": " << N(r.exposure);
  for (const MetricSpec &m : MetricTable())
    o << ", \"" << m.key << "\": " << (b.*m.use ? N(b.*m.bound) : std::string("null"));
  o << ", \"tileSize\": " << b.tileSize << "},\n";
  // The headline: measured and predicted equal-quality speed-up.
  const LscCandidate &c = r.Chosen();
  o << "  \"speedup\": {\"measured\": " << (r.verified ? N(r.measuredSpeedup) : "null")
    << ", \"measuredLow\": " << (r.verified ? N(r.measuredSpeedupLow) : "null")
    << ", \"measuredHigh\": " << (r.verified ? N(r.measuredSpeedupHigh) : "null")
    << ", \"predicted\": " << (c.piloted ? N(c.predictedSpeedup) : "null")
    << ", \"predictedLow\": " << (c.piloted ? N(c.predictedSpeedupLow) : "null")
    << ", \"predictedHigh\": " << (c.piloted ? N(c.predictedSpeedupHigh) : "null") << "},\n";
  o << "  \"decision\": {\"confidence\": " << N(r.confidence) << ", \"z\": " << N(r.decisionZ)
    << ", \"confirmedOnFreshData\": " << (r.confirmedOnFreshData ? "true" : "false")
    << ", \"searchSpp\": " << r.searchSpp << ", \"totalSpp\": " << r.totalSpp << ", \"stopReason\": " << J(r.stopReason)
    << ", \"choice\": " << J(r.choiceReason) << ", \"chosen\": " << r.chosen << ",\n    \"passes\": [";
  for (size_t i = 0; i < r.passes.size(); ++i) {
    const LscPass &p = r.passes[i];
    o << (i ? ", " : "") << "{\"spp\": " << p.spp << ", \"role\": " << J(p.role) << ", \"cpuSeconds\": " << N(p.cpuSeconds)
      << ", \"wallSeconds\": " << N(p.wallSeconds) << ", \"candidateLights\": " << p.candidateLights
      << ", \"confirmed\": " << (p.confirmed ? "true" : "false") << "}";
  }
  o << "],\n    \"candidates\": [\n";
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const LscCandidate &k = r.candidates[i];
    o << "      {\"lights\": " << k.lights << ", \"confirmed\": " << (k.confirmed ? "true" : "false")
      << ", \"change\": " << ChangeJson(k.change) << ", \"duplicatesMerged\": " << k.duplicatesMerged;
    if (k.piloted)
      o << ", \"pilotCpuPerSpp\": " << N(k.pilotCpuPerSpp) << ", \"pilotCostPerSpp\": " << N(k.pilotCostPerSpp)
        << ", \"pilotVariance\": " << N(k.pilotVariance) << ", \"pilotSeeds\": " << k.pilotSeeds
        << ", \"predictedSpeedup\": " << N(k.predictedSpeedup)
        << ", \"predictedSpeedupLow\": " << N(k.predictedSpeedupLow)
        << ", \"predictedSpeedupHigh\": " << N(k.predictedSpeedupHigh);
    o << ", \"groupScales\": [";
    for (size_t g = 0; g < k.groupScales.size(); ++g) o << (g ? ", " : "") << N(k.groupScales[g]);
    o << "]}" << (i + 1 < r.candidates.size() ? "," : "") << "\n";
  }
  o << "    ]},\n";
  o << "  \"metrics\": {\"search\": " << MetricsJson(r.searchMetrics) << ",\n    \"full\": " << MetricsJson(r.fullMetrics);
  if (r.hasNoiseFloor) o << ",\n    \"noiseFloor\": " << MetricsJson(r.noiseFloor);
  o << "},\n";
  o << "  \"verification\": {\"performed\": " << (r.verified ? "true" : "false");
  if (r.verified)
    o << ", \"passed\": " << (r.verifyPassed ? "true" : "false") << ", \"change\": " << ChangeJson(r.verifyChange)
      << ", \"plain\": " << MetricsJson(r.verifyPlain) << ", \"originalCpuSeconds\": " << N(r.originalRenderSeconds)
      << ", \"reducedCpuSeconds\": " << N(r.reducedRenderSeconds) << ", \"originalVariance\": " << N(r.originalVariance)
      << ", \"reducedVariance\": " << N(r.reducedVariance) << ", \"reducedBias2\": " << N(r.reducedBias2)
      << ", \"seeds\": " << r.verifySeeds;
  o << ", \"message\": " << J(r.verifyMessage) << "},\n";
  o << "  \"timings\": {\"decide\": " << N(r.decideSeconds) << ", \"optimize\": " << N(r.optimizeSeconds)
    << ", \"rewrite\": " << N(r.rewriteSeconds) << ", \"verify\": " << N(r.verifySeconds) << ", \"total\": "
    << N(r.totalSeconds) << ", \"renderCpu\": " << N(r.renderCpuSeconds) << "},\n";
  o << "  \"warnings\": [";
  for (size_t i = 0; i < r.warnings.size(); ++i) o << (i ? ", " : "") << J(r.warnings[i]);
  o << "],\n  \"optimizerNotes\": " << J(r.optimizerNotes) << ",\n";
  o << "  \"essentialGroups\": [";
  for (size_t i = 0; i < r.essentialGroups.size(); ++i) o << (i ? ", " : "") << r.essentialGroups[i];
  o << "],\n  \"groupScales\": [";
  for (size_t i = 0; i < r.groupScales.size(); ++i) o << (i ? ", " : "") << N(r.groupScales[i]);
  o << "],\n  \"lights\": [\n";
  for (size_t i = 0; i < r.lights.size(); ++i) {
    const LightReport &l = r.lights[i];
    o << "    {\"id\": " << l.light << ", \"location\": " << J(l.location) << ", \"type\": " << J(l.type)
      << ", \"area\": " << (l.isArea ? "true" : "false") << ", \"group\": " << l.group << ", \"groupName\": "
      << J(l.groupName) << ", \"kept\": " << (l.kept ? "true" : "false") << ", \"scale\": " << N(l.scale)
      << ", \"contributionShare\": " << N(l.contributionShare) << ", \"editable\": " << (l.editable ? "true" : "false");
    if (!l.note.empty()) o << ", \"note\": " << J(l.note);
    o << "}" << (i + 1 < r.lights.size() ? "," : "") << "\n";
  }
  o << "  ],\n  \"trace\": [";
  for (size_t i = 0; i < r.trace.size(); ++i)
    o << (i ? ", " : "") << "[" << r.trace[i].iteration << ", " << N(r.trace[i].fitness) << ", " << r.trace[i].lightsOn
      << ", " << N(r.trace[i].difference) << "]";
  o << "],\n  \"viewer\": {\"embedded\": " << (viewer && !viewer->html.empty() ? "true" : "false")
    << ", \"bytes\": " << (viewer ? viewer->bytes : 0) << ", \"note\": " << J(viewer ? viewer->note : std::string())
    << "},\n  \"files\": [";
  for (size_t i = 0; i < r.writtenFiles.size(); ++i) o << (i ? ", " : "") << J(r.writtenFiles[i]);
  o << "]\n}\n";
  return o.str();
}

namespace {

std::string TraceSvg(const LscResult &r) {
  if (r.trace.empty()) return "<p>No optimizer trace.</p>";
  const double W = 640, H = 240, ml = 50, mr = 50, mt = 10, mb = 30;
  int it0 = r.trace.front().iteration, it1 = std::max(it0 + 1, r.trace.back().iteration);
  int lmax = 1;
  double fmin = 1e300, fmax = -1e300;
  for (const TraceEntry &t : r.trace) {
    lmax = std::max(lmax, t.lightsOn);
    if (std::isfinite(t.fitness) && t.fitness < 1e300) {
      fmin = std::min(fmin, t.fitness);
      fmax = std::max(fmax, t.fitness);
    }
  }
  if (!(fmax > fmin)) { fmax = fmin + 1; }
  auto X = [&](int it) { return ml + (W - ml - mr) * double(it - it0) / double(it1 - it0); };
  auto YL = [&](int l) { return mt + (H - mt - mb) * (1.0 - double(l) / lmax); };
  auto YF = [&](double f) { return mt + (H - mt - mb) * (1.0 - (f - fmin) / (fmax - fmin)); };
  std::ostringstream o;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" class=\"trace\">";
  o << "<rect x=\"" << ml << "\" y=\"" << mt << "\" width=\"" << W - ml - mr << "\" height=\"" << H - mt - mb
    << "\" fill=\"#fafafa\" stroke=\"#999\"/>";
  std::ostringstream pl, pf;
  size_t stride = std::max<size_t>(1, r.trace.size() / 800);
  for (size_t i = 0; i < r.trace.size(); i += stride) {
    const TraceEntry &t = r.trace[i];
    pl << F(X(t.iteration), 1) << "," << F(YL(t.lightsOn), 1) << " ";
    if (std::isfinite(t.fitness) && t.fitness < 1e300) pf << F(X(t.iteration), 1) << "," << F(YF(t.fitness), 1) << " ";
  }
  o << "<polyline fill=\"none\" stroke=\"#c33\" stroke-width=\"1.5\" points=\"" << pf.str() << "\"/>";
  o << "<polyline fill=\"none\" stroke=\"#36c\" stroke-width=\"1.5\" points=\"" << pl.str() << "\"/>";
  o << "<text x=\"" << ml << "\" y=\"" << H - 8 << "\" font-size=\"11\">" << it0 << "</text>";
  o << "<text x=\"" << W - mr - 30 << "\" y=\"" << H - 8 << "\" font-size=\"11\">" << it1 << "</text>";
  o << "<text x=\"" << W / 2 - 40 << "\" y=\"" << H - 8 << "\" font-size=\"11\">"
    << Esc(r.iterationLabel, true) << "</text>";
  o << "<text x=\"4\" y=\"" << mt + 10 << "\" font-size=\"11\" fill=\"#36c\">" << lmax << " lights</text>";
  o << "<text x=\"4\" y=\"" << H - mb << "\" font-size=\"11\" fill=\"#36c\">0</text>";
  o << "<text x=\"" << W - mr + 4 << "\" y=\"" << mt + 10 << "\" font-size=\"11\" fill=\"#c33\">" << F(fmax, 3) << "</text>";
  o << "<text x=\"" << W - mr + 4 << "\" y=\"" << H - mb << "\" font-size=\"11\" fill=\"#c33\">" << F(fmin, 3) << "</text>";
  o << "</svg><p class=\"legend\"><span style=\"color:#36c\">&#9632; lights on</span> &nbsp; "
    << "<span style=\"color:#c33\">&#9632; " << Esc(r.traceLabel, true)
    << "</span></p>";
  return o.str();
}

std::string MetricHeader(const Bounds &b) {
  std::ostringstream o;
  o << "<tr><th></th>";
  for (const MetricSpec &m : MetricTable())
    if (m.always || b.*m.use) o << "<th>" << Esc(m.label, true) << "</th>";
  o << "<th>max &Delta;E</th></tr><tr><td><i>bound</i></td>";
  for (const MetricSpec &m : MetricTable())
    if (m.always || b.*m.use) o << "<td>" << (b.*m.use ? F(b.*m.bound, m.digits) : "&ndash;") << "</td>";
  o << "<td>&ndash;</td></tr>";
  return o.str();
}

std::string MetricRow(const std::string &name, const MetricValues &m, const Bounds &b) {
  std::ostringstream o;
  o << "<tr><td>" << name << "</td>";
  for (const MetricSpec &spec : MetricTable())
    if (spec.always || b.*spec.use) {
      const bool over = spec.Active(b, &m) && !(m.*spec.value <= b.*spec.bound);
      o << "<td" << (over ? " class=\"fail\"" : "") << ">" << F(m.*spec.value, spec.digits) << "</td>";
    }
  o << "<td>" << F(m.maxDeltaE, 2) << "</td></tr>";
  return o.str();
}

}  // namespace

std::string LscReportHtml(const LscResult &r, const LscReportViewer *viewer) {
  std::ostringstream o;
  const Bounds &b = r.bounds;
  const LscCandidate &chosen = r.Chosen();
  o << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>LSC report: " << Esc(r.outputPath, true)
    << "</title>\n<style>body{font-family:sans-serif;margin:20px;color:#222}table{border-collapse:collapse;margin:8px 0}"
       "td,th{border:1px solid #ccc;padding:3px 8px;font-size:13px;text-align:right}th{background:#eee}"
       "td:first-child,th:first-child{text-align:left}.imgs{display:flex;gap:12px;flex-wrap:wrap}"
       ".imgs figure{margin:0}.imgs img{max-width:420px;border:1px solid #999;image-rendering:pixelated}"
       ".removed{color:#999}.warn{color:#a40}.ok{color:#070}.fail{color:#c00;font-weight:bold}"
       ".headline{font-size:20px}</style>\n";
  const bool withViewer = viewer && !viewer->html.empty();
  if (withViewer) o << "<style>\n" << MixerViewerCss() << "</style>\n";
  o << "</head><body>\n";
  o << "<h1>Light Source Cleaner</h1>\n";
  // Headline: the measured saving (what the user gets), beside the prediction.
  o << "<p class=\"headline\">";
  if (r.verified) {
    o << "Measured equal-quality speed-up <b>" << F(r.measuredSpeedup, 2) << "&times;</b> [" << F(r.measuredSpeedupLow, 2)
      << ", " << F(r.measuredSpeedupHigh, 2) << "] (95 % interval)";
    if (chosen.piloted) o << "; predicted " << F(chosen.predictedSpeedup, 2) << "&times;";
  } else if (chosen.piloted) {
    o << "Predicted equal-quality speed-up <b>" << F(chosen.predictedSpeedup, 2) << "&times;</b> ["
      << F(chosen.predictedSpeedupLow, 2) << ", " << F(chosen.predictedSpeedupHigh, 2) << "] (not verified)";
  } else {
    o << (r.reduced ? "Reduced scene (speed-up not measured)" : "No reduction: the original scene is the answer");
  }
  o << "</p>\n<p><b>" << r.lightsBefore << "</b> lights &rarr; <b>" << r.lightsAfter << "</b> (" << r.groupsBefore
    << " &rarr; " << r.groupsAfter << " light groups), objective <b>" << ObjectiveName(r.objective)
    << "</b>, optimizer <b>" << Esc(r.optimizer, true) << "</b>, output <code>" << Esc(r.outputPath, true)
    << "</code>.";
  if (r.duplicateLights > 0)
    o << " " << r.duplicateLights << " light(s) duplicate an earlier light up to power: merged into it.";
  o << " Bounds " << (r.withinBounds ? "<span class=\"ok\">hold</span>" : "<span class=\"fail\">not confirmed</span>")
    << " at " << F(100 * r.confidence, 0) << " % confidence"
    << (r.confirmedOnFreshData ? " (on data the search had not seen)" : "") << ". " << Esc(r.choiceReason, true)
    << ".</p>\n";
  if (r.rejected) o << "<p class=\"fail\">Verification failed: the answer was written as a .rejected.pbrt file.</p>\n";
  for (const std::string &w : r.warnings) o << "<p class=\"warn\">&#9888; " << Esc(w, true) << "</p>\n";
  if (!r.verifyMessage.empty())
    o << "<p class=\"" << (!r.verified ? "warn" : (r.verifyPassed ? "ok" : "fail")) << "\">" << Esc(r.verifyMessage, true)
      << "</p>\n";

  if (r.width > 0 && r.originalImage.size() == size_t(r.width) * size_t(r.height) * 3) {
    float hm = b.useP99DeltaE ? 2 * b.maxP99DeltaE : 4.6f;
    auto img = [&](const std::vector<unsigned char> &bytes, const char *alt, const std::string &cap) {
      std::vector<unsigned char> png = EncodePng(r.width, r.height, bytes);
      o << "<figure><img alt=\"" << alt << "\" src=\"data:image/png;base64," << Base64Encode(png) << "\"><figcaption>"
        << cap << "</figcaption></figure>";
    };
    o << "<h2>Original and reduced</h2>\n";
    if (withViewer) {
      o << "<p>The light mixer's viewer (<code>lsc-pbrt --mixer</code>) over the LSC's buffers ("
        << viewer->buffers->samplesPerPixel << " samples per pixel, every pass merged, as half floats): it opens on the LSC's answer (preset <i>"
        << Esc(LscAnswerPresetName(r), true)
        << "</i>); <b>A/B</b> (key B) flips to the original lighting; the heat map and the metrics compare the mix "
           "with the original on the buffers (noise included, as the row \"merged buffers\" below). Every group "
           "can be switched, scaled and tinted; <b>Save</b> writes a choice for <code>lsc-pbrt --lsc-apply</code>.</p>\n"
        << viewer->html;
    } else if (viewer && !viewer->note.empty()) {
      o << "<p class=\"warn\">" << Esc(viewer->note, true) << ".</p>\n";
    }
    o << "<h3>Still images</h3><div class=\"imgs\">";
    img(ToDisplayBytes(r.originalImage, r.exposure), "original", "original (all lights)");
    img(ToDisplayBytes(r.reducedImage, r.exposure), "reduced", "reduced (" + std::to_string(r.lightsAfter) + " lights)");
    img(DeltaEHeatMap(r.originalImage, r.reducedImage, r.exposure, hm), "error",
        "&Delta;E76 heat map of the buffers (noise included; white = " + F(hm, 1) + ")");
    o << "</div>\n";
  }

  o << "<h2>Decision</h2><p>" << r.totalSpp << " samples per pixel in " << r.passes.size() << " passes; "
    << Esc(r.stopReason, true) << ". Confidence bounds at z = " << F(r.decisionZ, 2)
    << " (5 % error for the whole run: every bound must hold, the answers are judged as a fixed sequence, "
       "the level is split over the passes).</p>";
  o << "<table><tr><th>pass</th><th>spp</th><th>role</th><th>CPU s</th><th>search keeps</th><th>confirmed</th></tr>";
  for (size_t i = 0; i < r.passes.size(); ++i) {
    const LscPass &p = r.passes[i];
    o << "<tr><td>" << i + 1 << "</td><td>" << p.spp << "</td><td>" << Esc(p.role, true) << "</td><td>"
      << F(p.cpuSeconds, 2) << "</td><td>" << (p.candidateLights >= 0 ? std::to_string(p.candidateLights) : "")
      << "</td><td>" << (p.confirmed ? "yes" : "") << "</td></tr>";
  }
  o << "</table>\n<table><tr><th>answer</th><th>lights</th><th>confirmed</th><th>upper bounds</th>"
       "<th>predicted speed-up</th></tr>";
  for (size_t i = 0; i < r.candidates.size(); ++i) {
    const LscCandidate &c = r.candidates[i];
    o << "<tr" << (int(i) == r.chosen ? " style=\"font-weight:bold\"" : "") << "><td>";
    if (i == 0)
      o << "original";
    else
      o << '#' << i;  // streamed, not "#" + to_string: g++ 12 -O3 warns falsely on that (GCC bug 105329)
    o << (int(i) == r.chosen ? " (chosen)" : "") << "</td><td>"
      << c.lights << "</td><td>" << (c.confirmed ? "yes" : "no") << "</td><td>"
      << (i == 0 ? std::string("&ndash;") : Esc(FormatMetrics(c.change.upper, b), true)) << "</td><td>"
      << (c.piloted ? F(c.predictedSpeedup, 2) + "&times; [" + F(c.predictedSpeedupLow, 2) + ", " +
                          F(c.predictedSpeedupHigh, 2) + "]"
                    : std::string("&ndash;"))
      << "</td></tr>";
  }
  o << "</table>\n";

  o << "<h2>Metrics</h2><table>" << MetricHeader(b);
  if (r.chosen > 0) {
    o << MetricRow("confirmation: estimated true change", chosen.change.estimate, b)
      << MetricRow("confirmation: upper bound (the decision)", chosen.change.upper, b);
  }
  o << MetricRow("search: estimated true change", r.searchMetrics, b)
    << MetricRow("merged buffers (plain, noise included)", r.fullMetrics, b);
  if (r.hasNoiseFloor) o << MetricRow("noise floor (half A vs half B)", r.noiseFloor, b);
  if (r.verified) {
    o << MetricRow("verification: estimated true change", r.verifyChange.estimate, b)
      << MetricRow("verification: lower bound (fails above a bound)", r.verifyChange.lower, b)
      << MetricRow("verification renders (plain, noise included)", r.verifyPlain, b);
  }
  o << "</table>\n";
  if (r.verified)
    o << "<p>Verification renders at the scene's own settings (" << r.verifySeeds << " seeds of each): original "
      << F(r.originalRenderSeconds, 2) << " CPU s, variance " << F(r.originalVariance, 5) << " per sample; reduced "
      << F(r.reducedRenderSeconds, 2) << " CPU s, variance " << F(r.reducedVariance, 5) << ", squared change "
      << F(r.reducedBias2, 7) << " (relMSE units).</p>\n";

  o << "<h2>Optimizer trace</h2>" << TraceSvg(r) << "\n";
  if (!r.optimizerNotes.empty()) o << "<p>" << Esc(r.optimizerNotes, true) << "</p>\n";

  o << "<h2>Lights</h2><table><tr><th>id</th><th>location</th><th>type</th><th>group</th><th>kept</th>"
       "<th>scale</th><th>contribution</th><th>note</th></tr>\n";
  for (const LightReport &l : r.lights) {
    o << "<tr" << (l.kept ? "" : " class=\"removed\"") << "><td>" << l.light << "</td><td>" << Esc(l.location, true)
      << "</td><td>" << Esc(l.isArea ? "area (" + l.type + ")" : l.type, true) << "</td><td>" << Esc(l.groupName, true)
      << "</td><td>" << (l.kept ? "kept" : "removed") << "</td><td>" << F(l.scale, 4) << "</td><td>"
      << F(100 * l.contributionShare, 2) << " %</td><td>" << Esc(l.note, true) << "</td></tr>\n";
  }
  o << "</table>\n";
  o << "<h2>Timings</h2><table><tr><th>phase</th><th>seconds</th></tr><tr><td>buffers and decision</td><td>"
    << F(r.decideSeconds, 3) << "</td></tr><tr><td>of which optimising</td><td>" << F(r.optimizeSeconds, 3)
    << "</td></tr><tr><td>rewrite</td><td>" << F(r.rewriteSeconds, 3) << "</td></tr><tr><td>verify</td><td>"
    << F(r.verifySeconds, 3) << "</td></tr><tr><td>total</td><td>" << F(r.totalSeconds, 3)
    << "</td></tr><tr><td>CPU s of the LSC's renders</td><td>" << F(r.renderCpuSeconds, 3) << "</td></tr></table>\n";
  o << "<h2>Files</h2><ul>";
  for (const std::string &f : r.writtenFiles) o << "<li><code>" << Esc(f, true) << "</code></li>";
  o << "</ul>\n</body></html>\n";
  return o.str();
}

bool WriteLscReport(const LscResult &r, const std::string &jsonPath, const std::string &htmlPath,
                    std::string *error, bool newFilesOnly, LscReportViewer *viewer) {
  if (viewer && !viewer->prepared) PrepareLscReportViewer(r, viewer);
  auto write = [&](const std::string &path, const std::string &text, AtomicFile &af) {
    std::ofstream os(af.TempPath(), std::ios::binary | std::ios::trunc);
    os.write(text.data(), std::streamsize(text.size()));
    os.close();
    if (!os) {
      if (error) *error = path + ": cannot write";
      return false;
    }
    return true;
  };
  const unsigned flags = newFilesOnly ? unsigned(AtomicFile::kNoReplace) : 0u;
  AtomicFile aj(jsonPath, flags), ah(htmlPath, flags);
  if (!write(jsonPath, LscReportJson(r, viewer), aj)) return false;
  if (!write(htmlPath, LscReportHtml(r, viewer), ah)) return false;
  return aj.Commit(error) && ah.Commit(error);
}

}  // namespace lsc
