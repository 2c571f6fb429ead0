#include "lsc/lsc_settings.h"

#include <cerrno>
#include <cstdlib>
#include <functional>
#include <sstream>

namespace lsc {
namespace {

float ToFloat(const std::string &name, const std::string &v) {
  char *end = nullptr;
  errno = 0;
  float x = std::strtof(v.c_str(), &end);
  if (v.empty() || errno || *end) throw LscError("lsc setting '" + name + "' expects a number, got '" + v + "'");
  return x;
}

long long ToInt(const std::string &name, const std::string &v, long long lo, long long hi) {
  char *end = nullptr;
  errno = 0;
  long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || errno || *end || x < lo || x > hi)
    throw LscError("lsc setting '" + name + "' expects an integer in [" + std::to_string(lo) + ", " +
                   std::to_string(hi) + "], got '" + v + "'");
  return x;
}

bool ToBool(const std::string &name, const std::string &v) {
  if (v == "on" || v == "true" || v == "1" || v == "yes") return true;
  if (v == "off" || v == "false" || v == "0" || v == "no") return false;
  throw LscError("lsc setting '" + name + "' expects on or off, got '" + v + "'");
}

struct Setting {
  const char *name;
  const char *help;
  std::function<void(LscOptions *, const std::string &, const std::string &)> apply;
};

const std::vector<Setting> &Settings() {
  static const std::vector<Setting> settings = {
      {"out", "output scene file (default <scene>.lsc.pbrt)",
       [](LscOptions *o, const std::string &, const std::string &v) { o->outputPath = v; }},
      {"outfile", "same as out",
       [](LscOptions *o, const std::string &, const std::string &v) { o->outputPath = v; }},
      {"optimizer", "sparse | ga (default sparse)",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         if (v != "sparse" && v != "ga") throw LscError("lsc setting '" + n + "' expects sparse or ga, got '" + v + "'");
         o->optimizer = v;
       }},
      {"max-mean-deltae", "mean CIELAB deltaE76 bound (default 1.0; 0 disables)",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         float x = ToFloat(n, v);
         o->bounds.useMeanDeltaE = x != 0;
         o->bounds.maxMeanDeltaE = x;
       }},
      {"max-p99-deltae", "99th-percentile deltaE76 bound (default 2.3; 0 disables)",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         float x = ToFloat(n, v);
         o->bounds.useP99DeltaE = x != 0;
         o->bounds.maxP99DeltaE = x;
       }},
      {"max-rel-l1", "HDR relative L1 bound (default 0.02; 0 disables)",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         float x = ToFloat(n, v);
         o->bounds.useRelL1 = x != 0;
         o->bounds.maxRelL1 = x;
       }},
      {"tile-factor", "no 16x16 tile's mean deltaE above factor x mean bound (default off)",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         o->bounds.useTileBound = true;
         o->bounds.tileFactor = ToFloat(n, v);
       }},
      {"max-simple-difference", "the thesis's mean absolute luminance difference as a bound",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         o->bounds.useSimpleDifference = true;
         o->bounds.maxSimpleDifference = ToFloat(n, v);
       }},
      {"max-luminance-mse", "the thesis's luminance MSE as a bound",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         o->bounds.useLuminanceMSE = true;
         o->bounds.maxLuminanceMSE = ToFloat(n, v);
       }},
      {"exposure", "exposure before sRGB tone mapping (default 1)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->exposure = ToFloat(n, v); }},
      {"mask", "image whose first channel weights pixels that must stay exact",
       [](LscOptions *o, const std::string &, const std::string &v) { o->maskPath = v; }},
      {"mask-max-deltae", "deltaE bound on masked pixels (default 0.5)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->bounds.maxMaskDeltaE = ToFloat(n, v); }},
      {"verify", "re-render the reduced and the original scene and compare (default on)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->verify = ToBool(n, v); }},
      {"in-place", "overwrite the input scene files",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->inPlace = ToBool(n, v); }},
      {"report", "write the HTML/JSON report (default on)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->writeReport = ToBool(n, v); }},
      {"ga-mode", "binary | float (default float: the thesis's 'include light-group scales')",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         if (v == "binary") o->ga.mode = GeneticOptions::Mode::Binary;
         else if (v == "float") o->ga.mode = GeneticOptions::Mode::Float;
         else throw LscError("lsc setting '" + n + "' expects binary or float, got '" + v + "'");
       }},
      {"ga-population", "chromosomes per generation (default 15)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->ga.populationSize = int(ToInt(n, v, 2, 100000)); }},
      {"ga-generations", "generations (default 1000)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->ga.generations = int(ToInt(n, v, 1, 100000000)); }},
      {"ga-seed", "the GA's random seed (default 1)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->ga.seed = uint64_t(ToInt(n, v, 0, (1LL << 62))); }},
      {"ga-weight-lightcount", "fitness weight of the number of lights on",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->ga.weightLightcount = ToFloat(n, v); }},
      {"ga-weight-difference", "fitness weight of the difference",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->ga.weightDifference = ToFloat(n, v); }},
      {"ga-threshold", "mean per-pixel luminance error above which a chromosome is unfit",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->ga.threshold = ToFloat(n, v); }},
      {"ga-difference", "simple | mse: the thesis's difference measure",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         if (v == "simple") o->ga.difference = GeneticOptions::Difference::Simple;
         else if (v == "mse") o->ga.difference = GeneticOptions::Difference::MeanSquared;
         else throw LscError("lsc setting '" + n + "' expects simple or mse, got '" + v + "'");
       }},
      {"ga-max-mutation-step", "largest change of a scale by one mutation",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->ga.maxMutationStep = ToFloat(n, v); }},
      {"ga-random-every-5th", "random initial values for every 5th chromosome (default off)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->ga.randomEvery5th = ToBool(n, v); }},
  };
  return settings;
}

std::string WithoutDashes(const std::string &s) {
  std::string r;
  for (char c : s)
    if (c != '-') r += c;
  return r;
}

}  // namespace

void ApplyLscSetting(LscOptions *options, const std::string &name, const std::string &value) {
  for (const Setting &s : Settings())
    if (name == s.name || WithoutDashes(name) == WithoutDashes(s.name)) {
      s.apply(options, s.name, value);
      return;
    }
  throw LscError("unknown lsc setting '" + name + "' (see lsc-pbrt --help)");
}

std::string LscSettingsHelp() {
  std::ostringstream os;
  for (const Setting &s : Settings()) os << "  --lsc-" << s.name << "  " << s.help << "\n";
  return os.str();
}

bool ExtractLscIntegrator(SceneDescription *scene, LscOptions *options) {
  if (scene->integrator.type != "lsc") return false;
  ParamSet inner;
  std::string innerType = "path";
  for (const Param &p : scene->integrator.params.Items()) {
    if (p.name == "integrator") {
      if (p.type != ParamType::String || p.strings.size() != 1)
        throw LscError(scene->Location(p.span) + ": error: \"integrator\" of Integrator \"lsc\" must be one string");
      innerType = p.strings[0];
      continue;
    }
    if (p.name.rfind("lsc.", 0) == 0) {
      std::string value;
      if (!p.strings.empty()) value = p.strings[0];
      else if (!p.bools.empty()) value = p.bools[0] ? "on" : "off";
      else if (!p.numbers.empty()) {
        std::ostringstream os;
        os.precision(9);
        os << p.numbers[0];
        value = os.str();
      }
      try {
        ApplyLscSetting(options, p.name.substr(4), value);
      } catch (const LscError &e) {
        throw LscError(scene->Location(p.span) + ": error: " + e.what());
      }
      continue;
    }
    inner.Add(p);
  }
  if (innerType == "lsc") throw LscError(scene->Location(scene->integrator.span) + ": error: Integrator \"lsc\" cannot wrap itself");
  scene->integrator.type = innerType;
  scene->integrator.params = inner;
  return true;
}

}  // namespace lsc
