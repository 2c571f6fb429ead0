#include "lsc/duplicate_lights.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <string>

#include "spectrum/spectrum_conversion.h"

namespace lsc {
namespace {

// The parameter that carries a light's radiant power with "scale" (pbrt-v3's
// lights multiply the two); "" for types this file does not merge.
const char *PowerParamName(const std::string &type) {
  if (type == "point" || type == "spot" || type == "goniometric" || type == "projection") return "I";
  if (type == "distant" || type == "infinite") return "L";
  return "";
}

void AppendBits(std::string *out, const void *data, size_t bytes) {
  out->append(static_cast<const char *>(data), bytes);
}

void AppendTransform(std::string *out, const Transform &t) {
  const Matrix4 &m = t.Matrix();
  AppendBits(out, m.m, sizeof(m.m));
}

// Everything of the light but its power, as bytes: equal keys, same light.
std::string Signature(const LightEntity &l, const char *powerName) {
  std::string key = l.type;
  key += '\0';
  AppendTransform(&key, l.lightToWorld.start);
  AppendTransform(&key, l.lightToWorld.end);
  AppendBits(&key, &l.lightToWorld.startTime, sizeof(float));
  AppendBits(&key, &l.lightToWorld.endTime, sizeof(float));
  key += l.outsideMedium;
  key += '\0';
  std::vector<std::string> params;
  for (const Param &p : l.params.Items()) {
    if (IsSpectrumType(p.type) && (p.name == "scale" || p.name == powerName)) continue;
    std::string s = p.name;
    s += '\0';
    s += ParamTypeName(p.type);
    s += '\0';
    for (double v : p.numbers) AppendBits(&s, &v, sizeof v);
    s += '\0';
    for (const std::string &str : p.strings) {
      s += str;
      s += '\0';
    }
    for (bool b : p.bools) s += b ? '1' : '0';
    s += '\0';
    AppendBits(&s, &p.floatTexture, sizeof p.floatTexture);
    AppendBits(&s, &p.spectrumTexture, sizeof p.spectrumTexture);
    params.push_back(std::move(s));
  }
  // pbrt-v3 looks parameters up by name: their order does not matter.
  std::sort(params.begin(), params.end());
  for (const std::string &s : params) {
    key += s;
    key += '\1';
  }
  return key;
}

// The light's power as RGB: its "I" or "L" times its "scale" (1 where not
// given); false when a spectrum cannot be converted (the light is not
// merged).
bool PowerRGB(const LightEntity &l, const char *powerName, const std::string &searchDirectory, Spectrum *out) {
  Spectrum power(1.f), scale(1.f);
  std::string err;
  const Param *p = l.params.FindSpectrum(powerName);
  if (p && !ConvertSpectrumParam(*p, &power, searchDirectory, &err)) return false;
  const Param *s = l.params.FindSpectrum("scale");
  if (s && !ConvertSpectrumParam(*s, &scale, searchDirectory, &err)) return false;
  *out = power * scale;
  return true;
}

// How far apart two channels' power ratios may be and still count as one
// factor. Scene text is written with a few significant digits (6 for %g, 5
// or fewer for %f of small values), so twins at another power, say I and 2 I,
// come out with ratios a few 1e-6 apart (3.6032 and 7.20641). 1e-4 takes
// five significant digits; the merged light's colour is then off by at most
// 1e-4 of that light's contribution, a hundredth of a deltaE where it lights
// a pixel alone: far below float film noise at any spp the LSC renders.
constexpr double kPowerRatioTolerance = 1e-4;

// b = k a for one k > 0 in all channels (within kPowerRatioTolerance); 0
// otherwise.
double ProportionalFactor(const Spectrum &a, const Spectrum &b) {
  int c = 0;
  for (int i = 1; i < 3; ++i)
    if (a[i] > a[c]) c = i;
  if (!(a[c] > 0) || !(b[c] > 0) || !std::isfinite(a[c]) || !std::isfinite(b[c])) return 0;
  const double k = double(b[c]) / double(a[c]);
  for (int i = 0; i < 3; ++i) {
    const double expect = k * double(a[i]);
    if (!(std::fabs(double(b[i]) - expect) <= kPowerRatioTolerance * std::max(double(b[i]), expect))) return 0;
  }
  return k;
}

}  // namespace

DuplicateLights FindDuplicateLights(const SceneDescription &scene, const std::vector<bool> &candidates) {
  const size_t L = scene.lights.size();
  DuplicateLights d;
  d.representative.resize(L);
  d.factor.assign(L, 1.0);
  for (size_t i = 0; i < L; ++i) d.representative[i] = int(i);
  // Lights of one signature, in file order; within them, the classes of
  // proportional power (each class's first light is its representative).
  std::map<std::string, std::vector<std::pair<int, Spectrum>>> bySignature;
  for (size_t i = 0; i < L; ++i) {
    const LightEntity &l = scene.lights[i];
    const char *powerName = PowerParamName(l.type);
    if (!candidates.empty() && !candidates[i]) continue;
    if (l.isArea || !*powerName || !l.lightGroup.empty() || l.object >= 0) continue;
    Spectrum power;
    if (!PowerRGB(l, powerName, scene.searchDirectory, &power)) continue;
    std::vector<std::pair<int, Spectrum>> &same = bySignature[Signature(l, powerName)];
    for (const auto &rep : same) {
      if (d.representative[size_t(rep.first)] != rep.first) continue;
      const double k = ProportionalFactor(rep.second, power);
      if (k > 0) {
        d.representative[i] = rep.first;
        d.factor[i] = k;
        ++d.duplicates;
        break;
      }
    }
    same.push_back({int(i), power});
  }
  return d;
}

std::vector<float> MergeDuplicateScales(const DuplicateLights &d, const std::vector<float> &lightScales) {
  std::vector<float> out = lightScales;
  if (d.duplicates == 0 || d.representative.size() != lightScales.size()) return out;
  std::vector<double> sum(lightScales.size(), 0.0);
  for (size_t i = 0; i < lightScales.size(); ++i)
    sum[size_t(d.representative[i])] += d.factor[i] * double(lightScales[i]);
  for (size_t i = 0; i < lightScales.size(); ++i) out[i] = d.representative[i] == int(i) ? float(sum[i]) : 0.f;
  return out;
}

}  // namespace lsc
