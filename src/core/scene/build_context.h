// State shared by the scene builder and the plugin factories it calls:
// the description, diagnostics with source locations, and the tables of
// textures and materials built so far.
#pragma once
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "parser/scene_description.h"
#include "spectrum/spectrum.h"
#include "util/repeat_limiter.h"

namespace lsc {

class Material;
template <typename T> class Texture;

struct BuildOptions {
  bool quiet = false;       // do not print diagnostics to stderr
  bool quick = false;       // pbrt-v3 --quick: fewer light/AO samples
  // Per SceneDescription::lights index (empty = all 1): multiplies emitted power.
  std::vector<float> lightScale;
  int sppOverride = -1;     // replaces the sampler's "pixelsamples" when > 0
  uint64_t seed = 0;        // sampler seed
  bool haveCrop = false;    // crop replaces Film "cropwindow"
  float crop[4] = {0, 1, 0, 1};
};

class SceneBuildContext {
 public:
  SceneBuildContext(const SceneDescription &desc, const BuildOptions &options)
      : desc(desc), options(options) {}

  // "file:line:col: warning: msg" (or without location for synthetic spans).
  void Warning(const SourceSpan &where, const std::string &msg);
  void Error(const SourceSpan &where, const std::string &msg);
  void Note(const SourceSpan &where, const std::string &msg);
  // Each message is printed at most RepeatLimiter::kShown times; this prints
  // "<kind>: <msg> ... and N more like it" for the rest (the builder calls
  // it at the end of the build, the renderer at the end of the render).
  void FlushRepeats();

  // Literal spectrum parameter of any spectrum type (rgb, xyz, blackbody,
  // spectrum). Returns false when absent.
  bool LookupSpectrum(const ParamSet &ps, const std::string &name, Spectrum *out);

  // The material of SceneDescription::materials[index], built on first use
  // (nullptr = interface / "none").
  std::shared_ptr<Material> GetMaterial(int index);

  const SceneDescription &desc;
  const BuildOptions options;
  std::vector<std::shared_ptr<Texture<float>>> floatTextures;       // by TextureEntity index
  std::vector<std::shared_ptr<Texture<Spectrum>>> spectrumTextures;  // by TextureEntity index
  std::vector<std::shared_ptr<Material>> materials;
  std::vector<char> materialBuilt;
  std::vector<Diagnostic> diagnostics;

 private:
  void Emit(Diagnostic::Severity sev, const SourceSpan &where, const std::string &msg);
  std::mutex mutex_;
  RepeatLimiter repeats_;
};

}  // namespace lsc
