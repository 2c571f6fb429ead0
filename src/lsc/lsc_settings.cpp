#include "lsc/lsc_settings.h"

#include "lsc/scale_optimizer.h"

#include <cerrno>
#include <cmath>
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
  std::string name;
  std::string help;
  std::function<void(LscOptions *, const std::string &, const std::string &)> apply;
};

double ToPositive(const std::string &name, const std::string &v, bool allowZero) {
  const float x = ToFloat(name, v);
  if (!std::isfinite(x) || x < 0 || (!allowZero && x == 0))
    throw LscError("lsc setting '" + name + "' expects a number " + (allowZero ? ">= 0" : "> 0") + ", got '" + v + "'");
  return x;
}

std::vector<Setting> MakeSettings() {
  std::vector<Setting> s = {
      {"out", "output scene file (default <scene>.lsc.pbrt)",
       [](LscOptions *o, const std::string &, const std::string &v) { o->outputPath = v; }},
      {"outfile", "same as out", [](LscOptions *o, const std::string &, const std::string &v) { o->outputPath = v; }},
      {"optimizer", ScaleOptimizerNames() + " (default sparse)",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         if (!ScaleOptimizerRegistry::Instance().Find(v))
           throw LscError("lsc setting '" + n + "' expects " + ScaleOptimizerNames() + ", got '" + v + "'");
         o->optimizer = v;
       }},
      {"objective",
       "time | lights: the answer with the shortest predicted equal-quality render time (default), "
       "or with the fewest lights",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         if (v == "time") o->objective = LscObjective::Time;
         else if (v == "lights") o->objective = LscObjective::Lights;
         else throw LscError("lsc setting '" + n + "' expects time or lights, got '" + v + "'");
       }},
      {"cost",
       "rays | cpu: a render's cost per sample in the time objective's predictions: rays traced (default; "
       "counted, so the same seed gives the same answer under any load) or measured CPU seconds",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         if (v == "rays") o->cost = LscCost::Rays;
         else if (v == "cpu") o->cost = LscCost::Cpu;
         else throw LscError("lsc setting '" + n + "' expects rays or cpu, got '" + v + "'");
       }},
      {"spp",
       "auto | N: samples per pixel of the buffers; auto (default) renders passes until the decision is "
       "confident; N: one search pass of N and one confirmation pass of N",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         if (v == "auto") o->spp = 0;
         else o->spp = int(ToInt(n, v, 2, 1 << 24));
       }},
      {"max-spp", "auto: the most samples per pixel of all buffer passes together (default 1024)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->maxSpp = int(ToInt(n, v, 4, 1 << 24)); }},
      {"time", "auto: no buffer pass that would end after this many seconds (default: no limit)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->maxSeconds = ToPositive(n, v, true); }},
      {"confidence", "confidence that the true change is within every bound (default 0.95)",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         const double c = ToFloat(n, v);
         if (!(c > 0.5 && c < 1))
           throw LscError("lsc setting '" + n + "' expects a number in (0.5, 1), got '" + v + "'");
         o->confidence = c;
       }},
      {"pilot-spp", "time objective: samples per pixel of each pilot render (default the scene's, >= 8)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->pilotSpp = int(ToInt(n, v, 2, 1 << 20)); }},
      {"pilot-precision",
       "time objective: pilot seeds are added until the chosen answer's 95 % interval is within this fraction of its "
       "prediction (default 0.25; at most pilot-max-seeds, and added renders cost at most what the buffers and first "
       "pilots did)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->pilotPrecision = ToPositive(n, v, false); }},
      {"verify-precision",
       "the verification adds render seeds until its measured speed-up's 95 % interval (from the variances) "
       "is within this fraction (default 0.15; at most pilot-max-seeds, and added renders cost at most what its first "
       "two of each did)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->verifyPrecision = ToPositive(n, v, false); }},
      {"pilot-max-seeds", "time objective: the most pilot renders per light set (default 8)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->maxPilotSeeds = int(ToInt(n, v, 2, 1024)); }},
      {"pilots", "time objective: confirmed answers measured by pilot renders (default 3)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->maxPilots = int(ToInt(n, v, 1, 64)); }},
      {"tile-factor", "sets the tile bound (max-tile-deltae) to factor x the mean deltaE bound and turns it on",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         o->bounds.useTileMeanDeltaE = true;
         o->bounds.maxTileMeanDeltaE = float(ToPositive(n, v, false)) * o->bounds.maxMeanDeltaE;
       }},
      {"exposure", "exposure before sRGB tone mapping (default 1)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->exposure = ToFloat(n, v); }},
      {"mask", "image whose first channel weights pixels that must stay exact",
       [](LscOptions *o, const std::string &, const std::string &v) { o->maskPath = v; }},
      {"merge-duplicates", "merge lights that duplicate another up to power into it (the same image; default on)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->mergeDuplicates = ToBool(n, v); }},
      {"verify", "re-render the reduced and the original scene: verdict and measured speed-up (default on)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->verify = ToBool(n, v); }},
      {"in-place", "overwrite the input scene files",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->inPlace = ToBool(n, v); }},
      {"report", "write the HTML/JSON report (default on)",
       [](LscOptions *o, const std::string &n, const std::string &v) { o->writeReport = ToBool(n, v); }},
      {"report-viewer",
       "MiB | off: the HTML report embeds the light mixer's viewer (original vs reduced, A/B) "
       "when its pixel data take at most this many MiB of the file (default 32)",
       [](LscOptions *o, const std::string &n, const std::string &v) {
         o->reportViewerMiB = v == "off" ? 0.0 : ToPositive(n, v, true);
       }},
  };
  // One bound setting per metric of the table: its value, 0 turns it off.
  for (const MetricSpec &m : MetricTable()) {
    const MetricSpec *spec = &m;
    s.push_back({m.flag, m.help, [spec](LscOptions *o, const std::string &n, const std::string &v) {
                   const float x = float(ToPositive(n, v, true));
                   o->bounds.*spec->use = x != 0;
                   if (x != 0) o->bounds.*spec->bound = x;
                 }});
  }
  // The optimizers' own settings: checked by creating the optimizer with it.
  for (const std::string &name : ScaleOptimizerRegistry::Instance().Names()) {
    const ScaleOptimizerEntry *e = ScaleOptimizerRegistry::Instance().Find(name);
    for (const OptimizerSetting &os : e->settings)
      s.push_back({os.name, os.help + " (optimizer " + name + ")",
                   [e](LscOptions *o, const std::string &n, const std::string &v) {
                     try {
                       e->create({{n, v}}, {});
                     } catch (const std::invalid_argument &err) {
                       throw LscError(err.what());
                     }
                     o->optimizerSettings.push_back({n, v});
                   }});
  }
  return s;
}

const std::vector<Setting> &Settings() {
  static const std::vector<Setting> settings = MakeSettings();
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
