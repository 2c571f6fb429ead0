#include "spectrum/spectrum_conversion.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numeric>
#include <sstream>

#include "spectrum/cie_data.h"
#include "util/input_files.h"

namespace lsc {

Spectrum XYZToRGB(float x, float y, float z) {
  return {3.240479f * x - 1.537150f * y - 0.498535f * z,
          -0.969256f * x + 1.875991f * y + 0.041556f * z,
          0.055648f * x - 0.204043f * y + 1.057311f * z};
}

void RGBToXYZ(const Spectrum &c, float xyz[3]) {
  xyz[0] = 0.412453f * c.r + 0.357580f * c.g + 0.180423f * c.b;
  xyz[1] = 0.212671f * c.r + 0.715160f * c.g + 0.072169f * c.b;
  xyz[2] = 0.019334f * c.r + 0.119193f * c.g + 0.950227f * c.b;
}

float InterpolateSpectrumSamples(const float *lambda, const float *values, int n, float l) {
  if (l <= lambda[0]) return values[0];
  if (l >= lambda[n - 1]) return values[n - 1];
  // Last index with lambda[i] <= l (so lambda[i + 1] > l: no division by 0).
  int offset = int(std::upper_bound(lambda, lambda + n, l) - lambda) - 1;
  offset = std::clamp(offset, 0, n - 2);
  float t = (l - lambda[offset]) / (lambda[offset + 1] - lambda[offset]);
  return Lerp(t, values[offset], values[offset + 1]);
}

void SampledToXYZ(const float *lambda, const float *values, int n, float xyz[3]) {
  xyz[0] = xyz[1] = xyz[2] = 0;
  if (n <= 0) return;
  if (!std::is_sorted(lambda, lambda + n)) {
    std::vector<int> order(static_cast<size_t>(n));
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return lambda[a] < lambda[b]; });
    std::vector<float> l(static_cast<size_t>(n)), v(static_cast<size_t>(n));
    for (int i = 0; i < n; ++i) { l[size_t(i)] = lambda[order[size_t(i)]]; v[size_t(i)] = values[order[size_t(i)]]; }
    SampledToXYZ(l.data(), v.data(), n, xyz);
    return;
  }
  for (int i = 0; i < kCieSamples; ++i) {
    float val = InterpolateSpectrumSamples(lambda, values, n, CieLambda(i));
    xyz[0] += val * kCieX[i];
    xyz[1] += val * kCieY[i];
    xyz[2] += val * kCieZ[i];
  }
  // pbrt-v3's normalisation: (range / samples) / integral of y-bar.
  float scale = (kCieLambdaMax - kCieLambdaMin) / (kCieYIntegral * float(kCieSamples));
  for (int c = 0; c < 3; ++c) xyz[c] *= scale;
}

Spectrum SpectrumFromSampled(const float *lambda, const float *values, int n) {
  float xyz[3];
  SampledToXYZ(lambda, values, n, xyz);
  return XYZToRGB(xyz[0], xyz[1], xyz[2]);
}

double Blackbody(double lambdaNm, double T) {
  if (T <= 0) return 0;
  const double c = 299792458., h = 6.62606957e-34, kb = 1.3806488e-23;
  double l = lambdaNm * 1e-9;
  double x = (h * c) / (l * kb * T);
  if (x > 700) return 0;  // exp overflow: the radiance underflows anyway
  return (2 * h * c * c) / (std::pow(l, 5) * std::expm1(x));
}

Spectrum BlackbodyNormalized(float T) {
  if (!(T > 0) || !std::isfinite(T)) return Spectrum(0.f);
  double lambdaMaxNm = 2.8977721e-3 / double(T) * 1e9;
  double maxL = Blackbody(lambdaMaxNm, T);
  float lambda[kCieSamples], v[kCieSamples];
  for (int i = 0; i < kCieSamples; ++i) {
    lambda[i] = CieLambda(i);
    v[i] = maxL > 0 ? float(Blackbody(lambda[i], T) / maxL) : 0.f;
  }
  return SpectrumFromSampled(lambda, v, kCieSamples);
}

namespace {

void SortPairs(std::vector<float> *lambda, std::vector<float> *values) {
  if (std::is_sorted(lambda->begin(), lambda->end())) return;
  std::vector<size_t> order(lambda->size());
  std::iota(order.begin(), order.end(), size_t(0));
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return (*lambda)[a] < (*lambda)[b]; });
  std::vector<float> l, v;
  for (size_t i : order) { l.push_back((*lambda)[i]); v.push_back((*values)[i]); }
  *lambda = std::move(l);
  *values = std::move(v);
}

// Validates (wavelength, value) pairs given as a flat list.
bool PairsFromNumbers(const std::vector<double> &numbers, std::vector<float> *lambda,
                      std::vector<float> *values, std::string *what) {
  if (numbers.empty()) { *what = "no values: expected (wavelength, value) pairs"; return false; }
  if (numbers.size() % 2 != 0) {
    *what = "odd number of values (" + std::to_string(numbers.size()) +
            "): expected (wavelength, value) pairs";
    return false;
  }
  lambda->clear();
  values->clear();
  for (size_t i = 0; i < numbers.size(); i += 2) {
    double l = numbers[i], v = numbers[i + 1];
    if (!std::isfinite(l) || l <= 0) {
      *what = "wavelength " + std::to_string(l) + " (pair " + std::to_string(i / 2 + 1) +
              ") is not a positive number of nanometres";
      return false;
    }
    if (!std::isfinite(v)) {
      *what = "value of pair " + std::to_string(i / 2 + 1) + " is not finite";
      return false;
    }
    lambda->push_back(float(l));
    values->push_back(float(v));
  }
  SortPairs(lambda, values);
  return true;
}

std::string ResolveAgainst(const std::string &dir, const std::string &name) {
  if (name.empty() || name[0] == '/' || dir.empty()) return name;
  return dir.back() == '/' ? dir + name : dir + "/" + name;
}

// Samples of a "spectrum" (inline, file or named) or "blackbody" parameter.
bool SampledFromParam(const Param &p, std::vector<float> *lambda, std::vector<float> *values,
                      const std::string &searchDirectory, std::string *error) {
  const std::string where = "\"" + p.typeName + " " + p.name + "\": ";
  auto fail = [&](const std::string &msg) {
    *error = where + msg;
    return false;
  };
  std::string what;
  if (p.type == ParamType::Blackbody) {
    if (p.numbers.size() < 2 || p.numbers.size() % 2 != 0 || !std::isfinite(p.numbers[0]) ||
        !std::isfinite(p.numbers[1]))
      return fail("expected [temperature scale] pairs");
    double T = p.numbers[0], s = p.numbers[1];
    double peak = T > 0 ? Blackbody(2.8977721e-3 / T * 1e9, T) : 0;
    lambda->clear();
    values->clear();
    for (int i = 0; i < kCieSamples; ++i) {
      lambda->push_back(CieLambda(i));
      values->push_back(peak > 0 ? float(s * Blackbody(CieLambda(i), T) / peak) : 0.f);
    }
    return true;
  }
  if (p.type != ParamType::Spectrum) return fail("not a sampled spectrum (rgb/xyz have no samples)");
  if (!p.numbers.empty()) {
    if (!PairsFromNumbers(p.numbers, lambda, values, &what)) return fail(what);
    return true;
  }
  if (p.strings.empty()) return fail("expected (wavelength, value) pairs, a file name or a spectrum name");
  const std::string &name = p.strings[0];
  if (GetNamedSpectrum(name, lambda, values)) return true;
  if (IsPbrtV4SpectrumName(name)) return fail("named spectrum " + name + " not available");
  std::string fileError;
  if (!ReadSpectrumFile(ResolveAgainst(searchDirectory, name), lambda, values, &fileError))
    return fail(fileError);
  return true;
}

}  // namespace

bool ReadSpectrumFile(const std::string &path, std::vector<float> *lambda, std::vector<float> *values,
                      std::string *error) {
  std::string why;
  if (!CheckInputFile(path, &why)) {
    *error = path + ": cannot open spectrum file: " + why;
    return false;
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *error = path + ": cannot open spectrum file";
    return false;
  }
  std::vector<double> numbers;
  std::string line;
  int lineNo = 0;
  std::vector<int> lineOf;  // line of each number, for the messages below
  while (std::getline(in, line)) {
    ++lineNo;
    size_t hash = line.find('#');
    if (hash != std::string::npos) line.resize(hash);
    size_t pos = 0;
    while (pos < line.size()) {
      while (pos < line.size() && std::isspace(static_cast<unsigned char>(line[pos]))) ++pos;
      if (pos >= line.size()) break;
      size_t end = pos;
      while (end < line.size() && !std::isspace(static_cast<unsigned char>(line[end]))) ++end;
      std::string tok = line.substr(pos, end - pos);
      char *endp = nullptr;
      errno = 0;
      double v = std::strtod(tok.c_str(), &endp);
      if (endp != tok.c_str() + tok.size() || tok.empty() || !std::isfinite(v)) {
        std::string shown = tok.size() > 40 ? tok.substr(0, 40) + "..." : tok;
        *error = path + ":" + std::to_string(lineNo) + ":" + std::to_string(pos + 1) +
                 ": expected a number in spectrum file, got '" + shown + "'";
        return false;
      }
      numbers.push_back(v);
      lineOf.push_back(lineNo);
      pos = end;
    }
    if (numbers.size() > (size_t(1) << 26)) {
      *error = path + ": spectrum file has too many values";
      return false;
    }
  }
  std::string what;
  if (!PairsFromNumbers(numbers, lambda, values, &what)) {
    *error = path + (numbers.empty() ? std::string() : ":" + std::to_string(lineOf.back())) + ": " + what;
    return false;
  }
  return true;
}

bool ConvertSpectrumParam(const Param &p, Spectrum *out, const std::string &searchDirectory,
                          std::string *error) {
  const std::string where = "\"" + p.typeName + " " + p.name + "\": ";
  auto fail = [&](const std::string &msg) {
    *error = where + msg;
    return false;
  };
  switch (p.type) {
    case ParamType::RGB:
    case ParamType::XYZ: {
      if (p.numbers.size() < 3) return fail("expected 3 values, got " + std::to_string(p.numbers.size()));
      for (int i = 0; i < 3; ++i)
        if (!std::isfinite(p.numbers[size_t(i)])) return fail("values must be finite");
      float a = float(p.numbers[0]), b = float(p.numbers[1]), c = float(p.numbers[2]);
      *out = p.type == ParamType::RGB ? Spectrum(a, b, c) : XYZToRGB(a, b, c);
      return true;
    }
    case ParamType::Blackbody: {
      // pbrt-v3 form: [T scale] pairs; FindOneSpectrum uses the first.
      if (p.numbers.size() < 2 || p.numbers.size() % 2 != 0)
        return fail("expected [temperature scale] pairs, got " + std::to_string(p.numbers.size()) +
                    " value(s)");
      double T = p.numbers[0], s = p.numbers[1];
      if (!std::isfinite(T) || !std::isfinite(s)) return fail("values must be finite");
      *out = BlackbodyNormalized(float(T)) * float(s);
      return true;
    }
    case ParamType::Spectrum: {
      std::vector<float> lambda, values;
      if (!SampledFromParam(p, &lambda, &values, searchDirectory, error)) return false;
      *out = SpectrumFromSampled(lambda, values);
      return true;
    }
    default:
      return fail("not a spectrum parameter");
  }
}

bool ParamSpectrumSamples(const ParamSet &params, std::string_view name, std::vector<float> *lambda,
                          std::vector<float> *values, const std::string &searchDirectory,
                          std::string *error) {
  error->clear();
  const Param *p = params.FindSpectrum(name);
  if (!p) return false;
  return SampledFromParam(*p, lambda, values, searchDirectory, error);
}

bool ParamSpectrum(const ParamSet &params, std::string_view name, Spectrum *out,
                   const std::string &searchDirectory, std::string *error) {
  error->clear();
  const Param *p = params.FindSpectrum(name);
  if (!p) return false;
  return ConvertSpectrumParam(*p, out, searchDirectory, error);
}

}  // namespace lsc
