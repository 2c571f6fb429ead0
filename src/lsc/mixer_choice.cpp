#include "lsc/mixer_choice.h"

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>

#include "lsc/json_value.h"
#include "lsc/light_source_cleaner.h"
#include "spectrum/spectrum_conversion.h"

namespace lsc {

namespace {
std::string At(const std::string &name, const JsonValue &v) {
  return name + ":" + std::to_string(v.line) + ":" + std::to_string(v.column) + ": error: ";
}
}  // namespace

MixerChoice ParseMixerChoice(const std::string &text, const std::string &name) {
  JsonValue doc;
  try {
    doc = ParseJson(text, name);
  } catch (const JsonError &e) {
    throw LscError(e.what());
  }
  MixerChoice c;
  c.path = name;
  if (!doc.IsObject()) throw LscError(At(name, doc) + "a mixer choice is a JSON object");
  const JsonValue *format = doc.Find("format");
  if (!format || !format->IsString() || format->string != "lsc-mixer-choice-1")
    throw LscError(At(name, format ? *format : doc) + "expected \"format\": \"lsc-mixer-choice-1\"");
  if (const JsonValue *s = doc.Find("scene"); s && s->IsString()) c.scene = s->string;
  for (const char *k : {"width", "height"})
    if (const JsonValue *v = doc.Find(k)) {
      if (!v->IsNumber() || v->number < 0 || v->number != std::floor(v->number) || v->number > 1e6)
        throw LscError(At(name, *v) + "\"" + k + "\" must be a non-negative integer");
      (k[0] == 'w' ? c.width : c.height) = int(v->number);
    }
  const JsonValue *groups = doc.Find("groups");
  if (!groups || !groups->IsArray()) throw LscError(At(name, groups ? *groups : doc) + "expected \"groups\": [...]");
  std::map<std::string, int> seen;
  for (const JsonValue &g : groups->items) {
    if (!g.IsObject()) throw LscError(At(name, g) + "each group is an object {\"name\": ..., \"gain\": ...}");
    MixerGroupChoice x;
    x.line = g.line;
    x.column = g.column;
    const JsonValue *n = g.Find("name");
    if (!n || !n->IsString() || n->string.empty()) throw LscError(At(name, n ? *n : g) + "a group needs a \"name\"");
    x.name = n->string;
    if (seen.count(x.name))
      throw LscError(At(name, *n) + "group '" + x.name + "' is listed twice (first at line " +
                     std::to_string(seen[x.name]) + ")");
    seen[x.name] = n->line;
    if (const JsonValue *v = g.Find("gain")) {
      if (!v->IsNumber() || !(v->number >= 0) || !std::isfinite(v->number) || v->number > 1e30)
        throw LscError(At(name, *v) + "\"gain\" must be a number >= 0");
      x.gain = float(v->number);
    }
    if (const JsonValue *v = g.Find("tint"); v && !v->IsNull()) {
      if (!v->IsArray() || v->items.size() != 3) throw LscError(At(name, *v) + "\"tint\" must be [r, g, b]");
      for (int k = 0; k < 3; ++k) {
        const JsonValue &e = v->items[size_t(k)];
        if (!e.IsNumber() || !(e.number >= 0) || !std::isfinite(e.number) || e.number > 1e30)
          throw LscError(At(name, e) + "tint components must be numbers >= 0");
        x.tint[k] = float(e.number);
      }
    }
    if (const JsonValue *v = g.Find("kelvin"); v && !v->IsNull()) {
      if (!v->IsNumber() || !(v->number >= 100) || !(v->number <= 1e6))
        throw LscError(At(name, *v) + "\"kelvin\" must be a temperature between 100 and 1e6 K");
      x.kelvin = float(v->number);
      x.tint = BlackbodyNormalized(x.kelvin);
    }
    // "on" and "solo" are already folded into "gain" by the page; they are
    // checked only for type, so that a hand-edited file says what it means.
    for (const char *k : {"on", "solo"})
      if (const JsonValue *v = g.Find(k); v && !v->IsBool()) throw LscError(At(name, *v) + "\"" + k + "\" must be true or false");
    if (const JsonValue *v = g.Find("on"); v && !v->boolean && x.gain != 0)
      throw LscError(At(name, *v) + "group '" + x.name + "' is \"on\": false but has gain " + std::to_string(x.gain) +
                     " (the page writes gain 0 for a switched-off group)");
    c.groups.push_back(x);
  }
  return c;
}

MixerChoice ReadMixerChoice(const std::string &path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw LscError(path + ": cannot open the mixer choice");
  std::string text((std::istreambuf_iterator<char>(f)), {});
  return ParseMixerChoice(text, path);
}

std::vector<Spectrum> ChoiceGroupScales(const MixerChoice &choice, const std::vector<LightGroup> &groups) {
  std::vector<Spectrum> s(groups.size(), Spectrum(1.f));
  std::map<std::string, size_t> index;
  for (size_t g = 0; g < groups.size(); ++g) index[groups[g].name] = g;
  for (const MixerGroupChoice &x : choice.groups) {
    auto it = index.find(x.name);
    if (it == index.end()) {
      std::string names;
      for (size_t g = 0; g < groups.size() && g < 8; ++g) names += (g ? ", " : "") + groups[g].name;
      if (groups.size() > 8) names += ", ...";
      throw LscError(choice.path + ":" + std::to_string(x.line) + ":" + std::to_string(x.column) + ": error: group '" +
                     x.name + "' is not a light group of the scene (" + std::to_string(groups.size()) +
                     " groups: " + names + ")");
    }
    s[it->second] = x.Scale();
  }
  return s;
}

std::vector<LightChange> ChoiceLightChanges(const MixerChoice &choice, const std::vector<LightGroup> &groups,
                                            const std::vector<std::vector<int>> &groupLights, size_t numLights) {
  ChoiceGroupScales(choice, groups);  // the same errors for unknown names
  std::vector<LightChange> out(numLights);
  std::map<std::string, size_t> index;
  for (size_t g = 0; g < groups.size(); ++g) index[groups[g].name] = g;
  for (const MixerGroupChoice &x : choice.groups) {
    size_t g = index[x.name];
    if (g >= groupLights.size()) continue;
    for (int l : groupLights[g]) {
      if (l < 0 || size_t(l) >= numLights) continue;
      LightChange &c = out[size_t(l)];
      c.scale = x.gain;
      c.tint[0] = x.tint.r;
      c.tint[1] = x.tint.g;
      c.tint[2] = x.tint.b;
      c.kelvin = x.kelvin;
    }
  }
  return out;
}

std::vector<float> RecompositeRgb(const LightGroupImage &b, const std::vector<Spectrum> &s, int half) {
  std::vector<float> out(size_t(b.NumPixels()) * 3, 0.f);
  for (int g = 0; g < b.NumGroups(); ++g) {
    const Spectrum k = g < int(s.size()) ? s[size_t(g)] : Spectrum(1.f);
    if (k.IsBlack()) continue;
    std::vector<float> rgb = b.GroupRGB(g, half);
    for (size_t i = 0; i < out.size(); i += 3) {
      out[i] += k.r * rgb[i];
      out[i + 1] += k.g * rgb[i + 1];
      out[i + 2] += k.b * rgb[i + 2];
    }
  }
  return out;
}

}  // namespace lsc
