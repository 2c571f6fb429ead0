#include "lsc/mixer_page.h"

#include <Imath/half.h>
#include <zlib.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "lsc/light_source_cleaner.h"
#include "lsc/report.h"
#include "lsc/scene_rewriter.h"
#include "spectrum/spectrum_conversion.h"
#include "util/atomic_file.h"

namespace lsc {

namespace mixer_assets {
extern const char *const kMixerJs;
extern const char *const kMixerCss;
}  // namespace mixer_assets

namespace fs = std::filesystem;

namespace {

// JSON string; '<' and '>' escaped so that no "</script>" can appear.
std::string Js(const std::string &s) {
  std::string o = "\"";
  for (char ch : s) {
    unsigned char c = (unsigned char)ch;
    if (c == '"') o += "\\\"";
    else if (c == '\\') o += "\\\\";
    else if (c == '\n') o += "\\n";
    else if (c < 0x20 || c == '<' || c == '>' || c == '&') {
      char b[8];
      std::snprintf(b, sizeof b, "\\u%04x", c);
      o += b;
    } else o += ch;
  }
  return o + "\"";
}
std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", v);
  return b;
}
// Floats as the shortest text that reads back as the same float (2.3, not 2.29999995).
std::string NumF(float v) { return std::isfinite(v) ? FormatSceneNumber(v) : std::string("null"); }
std::string HtmlEsc(const std::string &s) {
  std::string o;
  for (char c : s) {
    if (c == '<') o += "&lt;";
    else if (c == '>') o += "&gt;";
    else if (c == '&') o += "&amp;";
    else if (c == '"') o += "&quot;";
    else o += c;
  }
  return o;
}
std::string WithoutColumn(const std::string &loc) {
  size_t last = loc.rfind(':');
  if (last == std::string::npos) return loc;
  size_t prev = loc.rfind(':', last - 1);
  if (prev == std::string::npos) return loc;
  return loc.substr(0, last);
}

void PutU32(std::vector<unsigned char> *o, uint32_t v) {
  for (int k = 0; k < 4; ++k) o->push_back((unsigned char)(v >> (8 * k)));
}

// One group's block (see the header), deflated when that pays.
std::vector<unsigned char> EncodeGroup(const std::vector<float> &rgb, int width, int height, const MixerPageOptions &o,
                                       size_t *runPixels, bool *deflated) {
  const size_t n = size_t(width) * size_t(height);
  std::vector<uint16_t> h(3 * n);
  for (size_t i = 0; i < 3 * n; ++i) h[i] = Imath::half(rgb[i]).bits();
  auto lit = [&](size_t p) { return (h[3 * p] | h[3 * p + 1] | h[3 * p + 2]) != 0; };
  // Runs of lit pixels; a dark gap shorter than kGap joins its neighbours
  // (a run costs two varints, 2-3 bytes; a dark pixel inside one 6 bytes).
  constexpr size_t kGap = 2;
  std::vector<std::pair<size_t, size_t>> runs;  // [begin, end)
  for (size_t p = 0; p < n;) {
    if (!lit(p)) { ++p; continue; }
    size_t e = p + 1;
    while (e < n && lit(e)) ++e;
    if (!runs.empty() && p - runs.back().second < kGap) runs.back().second = e;
    else runs.push_back({p, e});
    p = e;
  }
  size_t m = 0;
  for (auto &r : runs) m += r.second - r.first;
  *runPixels = m;
  // Runs as LEB128 varints (gap, length): noise makes many short runs.
  std::vector<unsigned char> varints;
  auto leb = [&](size_t v) {
    do {
      unsigned char b = (unsigned char)(v & 0x7f);
      v >>= 7;
      varints.push_back(v ? (unsigned char)(b | 0x80) : b);
    } while (v);
  };
  size_t end = 0;
  for (auto &r : runs) {
    leb(r.first - end);
    leb(r.second - r.first);
    end = r.second;
  }
  if (varints.size() % 2) varints.push_back(0);  // the values start 2-byte aligned
  std::vector<unsigned char> block;
  block.reserve(12 + varints.size() + 6 * m);
  PutU32(&block, uint32_t(runs.size()));
  PutU32(&block, uint32_t(m));
  PutU32(&block, uint32_t(varints.size()));
  block.insert(block.end(), varints.begin(), varints.end());
  // The run pixels' half floats, interleaved RGB, little-endian: the
  // browser reads them in place (a Uint16Array over the decoded bytes).
  for (auto &r : runs)
    for (size_t i = 3 * r.first; i < 3 * r.second; ++i) {
      block.push_back((unsigned char)(h[i] & 0xff));
      block.push_back((unsigned char)(h[i] >> 8));
    }
  *deflated = false;
  if (o.zlibLevel <= 0) return block;
  uLongf len = compressBound(uLong(block.size()));
  std::vector<unsigned char> out(len);
  if (compress2(out.data(), &len, block.data(), uLong(block.size()), o.zlibLevel) != Z_OK)
    throw LscError("mixer page: zlib compression failed");
  // Inflating in the browser costs more than reading base64: keep the
  // block raw unless deflate saves a quarter of it.
  if (double(len) > 0.75 * double(block.size())) return block;
  out.resize(len);
  *deflated = true;
  return out;
}

std::string BoundsJson(const Bounds &b) {
  std::ostringstream o;
  o << "{\"maxMeanDeltaE\": " << (b.useMeanDeltaE ? NumF(b.maxMeanDeltaE) : "null")
    << ", \"maxP99DeltaE\": " << (b.useP99DeltaE ? NumF(b.maxP99DeltaE) : "null")
    << ", \"maxRelL1\": " << (b.useRelL1 ? NumF(b.maxRelL1) : "null") << "}";
  return o.str();
}

std::string BlackbodyJson() {
  using T = MixerBlackbodyTable;
  std::ostringstream o;
  o << "{\"min\": " << T::kMin << ", \"max\": " << T::kMax << ", \"step\": " << T::kStep << ", \"rgb\": [";
  for (int k = T::kMin; k <= T::kMax; k += T::kStep) {
    Spectrum s = BlackbodyNormalized(float(k));
    o << (k > T::kMin ? "," : "") << NumF(s.r) << "," << NumF(s.g) << "," << NumF(s.b);
  }
  o << "]}";
  return o.str();
}

}  // namespace

std::vector<MixerGroupInfo> MixerGroupsFor(const SceneDescription &scene, const LightGroupImage &buffers) {
  std::vector<std::vector<int>> groupLights = CheckBuffersMatchScene(scene, buffers);
  SceneRewriter rewriter(scene);
  const std::vector<LightEditability> &ed = rewriter.Editability();
  const int G = buffers.NumGroups();
  std::vector<double> lum(size_t(G), 0.0);
  double total = 0;
  for (int g = 0; g < G; ++g) {
    std::vector<float> img = buffers.GroupRGB(g, -1);
    double s = 0;
    for (size_t p = 0; p < img.size(); p += 3) s += Rec709Luminance(img[p], img[p + 1], img[p + 2]);
    lum[size_t(g)] = std::max(0.0, s);
    total += lum[size_t(g)];
  }
  std::vector<MixerGroupInfo> out(static_cast<size_t>(G));
  for (int g = 0; g < G; ++g) {
    MixerGroupInfo &m = out[size_t(g)];
    m.name = buffers.Groups()[size_t(g)].name;
    m.lights = groupLights[size_t(g)];
    m.share = total > 0 ? lum[size_t(g)] / total : 0;
    if (m.lights.empty()) {
      m.type = "not a light";
      m.editable = false;
      m.note = "a contribution without a light (kept as rendered)";
      continue;
    }
    std::map<std::string, int> types;
    for (int l : m.lights) {
      const LightEntity &le = scene.lights[size_t(l)];
      types[le.isArea ? "area " + le.type : le.type]++;
      if (!ed[size_t(l)].removable || !ed[size_t(l)].scalable) {
        m.editable = false;
        if (m.note.empty()) m.note = WithoutColumn(scene.Location(le.span)) + ": " + ed[size_t(l)].reason;
      }
    }
    if (types.size() == 1)
      m.type = (m.lights.size() > 1 ? std::to_string(m.lights.size()) + " x " : std::string()) + types.begin()->first;
    else
      m.type = "mixed (" + std::to_string(m.lights.size()) + " lights)";
    m.location = WithoutColumn(scene.Location(scene.lights[size_t(m.lights[0])].span));
    if (m.lights.size() > 1) m.location += " +" + std::to_string(m.lights.size() - 1);
  }
  return out;
}

std::string MixerViewerCss() { return mixer_assets::kMixerCss; }

std::string MixerViewerHtml(const MixerPageInput &in, const std::string &headingHtml, const MixerPageOptions &opt,
                            MixerPageStats *stats) {
  auto t0 = std::chrono::steady_clock::now();
  const int G = int(in.groups.size());
  if (!in.buffers || in.buffers->NumGroups() != G || in.buffers->Width() != in.width ||
      in.buffers->Height() != in.height)
    throw LscError("mixer page: the group list does not match the buffers");
  const LightGroupImage &b = *in.buffers;
  const size_t n = size_t(in.width) * size_t(in.height);
  MixerPageStats st;
  st.halfBytes = size_t(G) * n * 6;
  st.floatBytes = size_t(G) * n * 12;
  std::ostringstream data, groupsJson;
  for (int g = 0; g < G; ++g) {
    size_t lit = 0;
    bool deflated = false;
    std::vector<unsigned char> z = EncodeGroup(b.GroupRGB(g, -1), in.width, in.height, opt, &lit, &deflated);
    st.dataBytes += z.size();
    st.runPixels += lit;
    st.deflatedGroups += deflated;
    if (opt.maxDataBytes > 0 && st.dataBytes > opt.maxDataBytes) {  // stop here: no viewer
      st.overLimit = true;
      st.encodedGroups = g + 1;
      st.encodeSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (stats) *stats = st;
      return std::string();
    }
    data << "<script type=\"application/octet-stream\" id=\"lsc-g" << g << "\">" << Base64Encode(z) << "</script>\n";
    groupsJson << (g ? ",\n  " : "") << "{\"id\": \"lsc-g" << g << "\", \"bytes\": " << z.size()
               << ", \"deflated\": " << (deflated ? "true" : "false") << "}";
  }
  st.encodedGroups = G;

  // Metadata for the script.
  std::ostringstream m;
  fs::path scene(in.scenePath);
  float heatMax = in.bounds.useP99DeltaE ? 2 * in.bounds.maxP99DeltaE : 4.6f;  // as the LSC report
  m << "{\"format\": \"lsc-mixer-1\", \"title\": " << Js(in.title) << ", \"scene\": " << Js(in.scenePath)
    << ", \"sceneStem\": " << Js(scene.stem().string()) << ",\n \"width\": " << in.width << ", \"height\": " << in.height
    << ", \"exposure\": " << NumF(in.exposure) << ", \"heatMax\": " << NumF(heatMax)
    << ", \"bounds\": " << BoundsJson(in.bounds) << ",\n \"groups\": [";
  for (int g = 0; g < G; ++g) {
    const MixerGroupInfo &x = in.groups[size_t(g)];
    m << (g ? ",\n  " : "\n  ") << "{\"name\": " << Js(x.name) << ", \"type\": " << Js(x.type)
      << ", \"location\": " << Js(x.location) << ", \"share\": " << Num(x.share) << ", \"lights\": [";
    for (size_t k = 0; k < x.lights.size(); ++k) m << (k ? ", " : "") << x.lights[k];
    m << "], \"editable\": " << (x.editable ? "true" : "false");
    if (!x.note.empty()) m << ", \"note\": " << Js(x.note);
    m << "}";
  }
  m << "],\n \"presets\": [";
  bool initialFound = in.initialPreset.empty();
  for (size_t p = 0; p < in.presets.size(); ++p) {
    const MixerPreset &pr = in.presets[p];
    if (int(pr.scales.size()) != G) throw LscError("mixer page: preset '" + pr.name + "' has the wrong size");
    initialFound = initialFound || pr.name == in.initialPreset;
    m << (p ? ", " : "") << "{\"name\": " << Js(pr.name) << ", \"scales\": [";
    for (int g = 0; g < G; ++g) m << (g ? ", " : "") << NumF(pr.scales[size_t(g)]);
    m << "]}";
  }
  if (!initialFound) throw LscError("mixer page: no preset '" + in.initialPreset + "' to start from");
  m << "],\n \"initialPreset\": " << Js(in.initialPreset);
  m << ",\n \"blackbody\": " << BlackbodyJson() << ",\n \"data\": {\"encoding\": \"half-runs-1\", \"groups\": [\n  " << groupsJson.str() << "]}}";

  const Bounds &bd = in.bounds;
  auto bound = [](bool on, float v) { return on ? NumF(v) : std::string("&ndash;"); };
  std::ostringstream h;
  h << "<div class=\"lsc-mixer" << (opt.embedded ? " embedded" : "") << "\" id=\"lsc-mixer\">\n<div class=\"vhead\">"
    << headingHtml << "<span class=\"info\">" << HtmlEsc(in.title) << " &middot; " << in.width << "x" << in.height
    << " &middot; " << G << " light groups</span><span id=\"status\">loading&hellip;</span></div>\n"
    << "<main>\n<section id=\"view\">\n<div class=\"toolbar\">"
    << "<button id=\"ab\" title=\"A/B against the original lighting (key B)\">A: mix</button>"
    << "<label>exposure <input type=\"range\" id=\"exposure\" min=\"-6\" max=\"6\" step=\"0.1\" value=\"0\"> "
    << "<input type=\"number\" id=\"exposure-num\" min=\"-10\" max=\"10\" step=\"0.1\" value=\"0\"> EV</label>"
    << "<label>preset <select id=\"preset\"><option value=\"\">original lighting</option></select></label>"
    << "<button id=\"reset\">reset</button><button id=\"save\" title=\"download the gains and tints as JSON "
       "(lsc-pbrt --lsc-apply)\">Save</button>"
    << "<label title=\"auto: WebGL2 on a GPU, the CPU where WebGL2 is a software rasteriser (it is slower there)\">"
       "renderer <select id=\"renderer-pick\"><option value=\"auto\">auto</option><option value=\"webgl2\">WebGL2"
       "</option><option value=\"cpu\">CPU</option></select></label><span id=\"renderer-why\"></span></div>\n"
    << "<div class=\"canvas-wrap\"><canvas id=\"lsc-canvas\" width=\"" << 2 * in.width << "\" height=\"" << in.height
    << "\"></canvas></div>\n<div class=\"labels\"><span>image (A: the mix, B: the original)</span><span>&Delta;E76 "
       "against the original (black 0, white &ge; "
    << NumF(heatMax) << ")</span></div>\n"
    << "<div id=\"metrics\"><span class=\"k\">mean &Delta;E76</span><span class=\"v\" id=\"m-mean\">&ndash;</span>"
    << "<span class=\"k\">bound</span><span class=\"v\">" << bound(bd.useMeanDeltaE, bd.maxMeanDeltaE) << "</span>"
    << "<span class=\"k\">p99 &Delta;E76</span><span class=\"v\" id=\"m-p99\">&ndash;</span>"
    << "<span class=\"k\">bound</span><span class=\"v\">" << bound(bd.useP99DeltaE, bd.maxP99DeltaE) << "</span>"
    << "<span class=\"k\">relL1 (HDR)</span><span class=\"v\" id=\"m-rel\">&ndash;</span>"
    << "<span class=\"k\">bound</span><span class=\"v\">" << bound(bd.useRelL1, bd.maxRelL1) << "</span>"
    << "<span class=\"k\">groups on</span><span class=\"v\" id=\"m-on\">&ndash;</span>"
    << "<span class=\"k\">metric exposure</span><span class=\"v\">" << NumF(in.exposure) << "</span></div>\n"
    << "</section>\n<section id=\"panel\">\n<div class=\"head\"><input type=\"search\" id=\"search\" "
       "placeholder=\"search name, type, file\"><select id=\"sort\"><option value=\"share\">by share</option>"
       "<option value=\"name\">by name</option><option value=\"file\">scene order</option></select>"
       "<label><input type=\"checkbox\" id=\"only-changed\"> changed only</label><button id=\"collapse-rows\">"
       "close colours</button><button id=\"collapse\">collapse list</button><span id=\"shown\"></span></div>\n"
       "<div id=\"rows\"></div>\n</section>\n</main>\n"
    << "<script type=\"application/json\" id=\"lsc-mixer-meta\">" << m.str() << "</script>\n"
    << data.str() << "<script>\n"
    << mixer_assets::kMixerJs << "</script>\n</div>\n";
  std::string html = h.str();
  st.htmlBytes = html.size();
  st.encodeSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (stats) *stats = st;
  return html;
}

std::string MixerPageHtml(const MixerPageInput &in, const MixerPageOptions &opt, MixerPageStats *stats) {
  MixerPageOptions o = opt;
  o.embedded = false;
  MixerPageStats st;
  std::string viewer = MixerViewerHtml(in, "<h1>Light mixer</h1>", o, &st);
  if (viewer.empty()) {
    if (stats) *stats = st;
    return std::string();
  }
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>Light mixer: " << HtmlEsc(in.title)
    << "</title>\n<style>\n" << mixer_assets::kMixerCss << "</style></head>\n<body class=\"lsc-mixer-page\">\n"
    << viewer << "</body></html>\n";
  std::string html = h.str();
  st.htmlBytes = html.size();
  if (stats) *stats = st;
  return html;
}

bool WriteMixerPage(const std::string &path, const std::string &html, std::string *error) {
  AtomicFile af(path);
  std::ofstream os(af.TempPath(), std::ios::binary | std::ios::trunc);
  os.write(html.data(), std::streamsize(html.size()));
  os.close();
  if (!os) {
    if (error) *error = path + ": cannot write";
    return false;
  }
  return af.Commit(error);
}

std::string DefaultMixerPagePath(const SceneDescription &scene) {
  if (scene.files.Count() == 0) return "scene.mixer.html";
  fs::path p(scene.files.Get(0).path);
  if (p.empty() || p == "-") return "scene.mixer.html";
  return (p.parent_path() / (p.stem().string() + ".mixer.html")).string();
}

}  // namespace lsc
