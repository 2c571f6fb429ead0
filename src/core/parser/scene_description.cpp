#include "parser/scene_description.h"

#include <cstring>
#include <filesystem>
#include <sstream>

namespace lsc {

namespace {
constexpr const char *kDirectiveNames[] = {
    "Identity", "Translate", "Scale", "Rotate", "LookAt", "CoordinateSystem", "CoordSysTransform",
    "Transform", "ConcatTransform", "TransformTimes", "ActiveTransform", "ReverseOrientation",
    "Camera", "Sampler", "Film", "PixelFilter", "Integrator", "Accelerator", "MakeNamedMedium",
    "MediumInterface", "WorldBegin", "WorldEnd", "AttributeBegin", "AttributeEnd",
    "TransformBegin", "TransformEnd", "Attribute", "Shape", "ObjectBegin", "ObjectEnd",
    "ObjectInstance", "LightSource", "AreaLightSource", "Material", "MakeNamedMaterial",
    "NamedMaterial", "Texture", "Include"};
constexpr int kNumDirectives = int(sizeof(kDirectiveNames) / sizeof(kDirectiveNames[0]));
static_assert(kNumDirectives == int(DirectiveKind::Include) + 1, "directive name table out of date");
}  // namespace

const char *DirectiveName(DirectiveKind k) {
  int i = int(k);
  return i >= 0 && i < kNumDirectives ? kDirectiveNames[i] : "?";
}

bool ParseDirectiveName(std::string_view s, DirectiveKind *k) {
  if (s.empty() || s[0] < 'A' || s[0] > 'Z') return false;
  for (int i = 0; i < kNumDirectives; ++i)
    if (s == kDirectiveNames[i]) {
      *k = DirectiveKind(i);
      return true;
    }
  return false;
}

std::string SceneDescription::ResolvePath(const std::string &name) const {
  if (name.empty() || searchDirectory.empty()) return name;
  std::filesystem::path p(name);
  if (p.is_absolute()) return name;
  return (std::filesystem::path(searchDirectory) / p).string();
}

// ---------------------------------------------------------------------------
// EquivalentScenes

namespace {

class Comparer {
 public:
  Comparer(const SceneDescription &a, const SceneDescription &b) : a_(a), b_(b) {
    Remap(a, &mapA_);
    Remap(b, &mapB_);
  }

  bool Run() {
    if (!Directives()) return false;
    return Entities();
  }
  std::string why;

 private:
  // Directive index -> index among non-Include directives.
  static void Remap(const SceneDescription &s, std::vector<int> *m) {
    m->resize(s.directives.size());
    int n = 0;
    for (size_t i = 0; i < s.directives.size(); ++i)
      (*m)[i] = s.directives[i].kind == DirectiveKind::Include ? -1 : n++;
  }
  int MapA(int i) const { return i < 0 || size_t(i) >= mapA_.size() ? -1 : mapA_[size_t(i)]; }
  int MapB(int i) const { return i < 0 || size_t(i) >= mapB_.size() ? -1 : mapB_[size_t(i)]; }

  bool Fail(const std::string &w) {
    why = w;
    return false;
  }

  static bool SameDoubles(const std::vector<double> &x, const std::vector<double> &y) {
    return x.size() == y.size() && (x.empty() || std::memcmp(x.data(), y.data(), x.size() * sizeof(double)) == 0);
  }
  static bool SameMatrix(const Transform &x, const Transform &y) {
    return std::memcmp(&x.Matrix(), &y.Matrix(), sizeof(Matrix4)) == 0 &&
           std::memcmp(&x.InverseMatrix(), &y.InverseMatrix(), sizeof(Matrix4)) == 0;
  }
  static bool SameAnim(const AnimatedTransform &x, const AnimatedTransform &y) {
    return SameMatrix(x.start, y.start) && SameMatrix(x.end, y.end) && x.startTime == y.startTime &&
           x.endTime == y.endTime;
  }

  bool Params(const ParamSet &x, const ParamSet &y, const std::string &where) {
    const auto &px = x.Items(), &py = y.Items();
    if (px.size() != py.size())
      return Fail(where + ": " + std::to_string(px.size()) + " vs " + std::to_string(py.size()) + " parameters");
    for (size_t i = 0; i < px.size(); ++i) {
      const Param &p = px[i], &q = py[i];
      std::string w = where + ": parameter \"" + p.name + "\"";
      if (p.type != q.type || p.name != q.name || p.typeName != q.typeName)
        return Fail(w + ": declaration differs (\"" + p.typeName + " " + p.name + "\" vs \"" + q.typeName + " " +
                    q.name + "\")");
      if (!SameDoubles(p.numbers, q.numbers)) return Fail(w + ": numbers differ");
      if (p.strings != q.strings) return Fail(w + ": strings differ");
      if (p.bools != q.bools) return Fail(w + ": bools differ");
      if (p.texture != q.texture || p.floatTexture != q.floatTexture || p.spectrumTexture != q.spectrumTexture)
        return Fail(w + ": resolved texture differs");
    }
    return true;
  }

  bool Directives() {
    std::vector<const Directive *> da, db;
    for (const Directive &d : a_.directives)
      if (d.kind != DirectiveKind::Include) da.push_back(&d);
    for (const Directive &d : b_.directives)
      if (d.kind != DirectiveKind::Include) db.push_back(&d);
    if (da.size() != db.size())
      return Fail("directive count " + std::to_string(da.size()) + " vs " + std::to_string(db.size()));
    for (size_t i = 0; i < da.size(); ++i) {
      const Directive &x = *da[i], &y = *db[i];
      std::string w = "directive " + std::to_string(i) + " (" + DirectiveName(x.kind) + " at " +
                      a_.Location(x.span) + ")";
      if (x.kind != y.kind) return Fail(w + ": kind differs (" + DirectiveName(y.kind) + ")");
      if (!SameDoubles(x.numbers, y.numbers)) return Fail(w + ": numbers differ");
      if (x.strings != y.strings) return Fail(w + ": string arguments differ");
      if (!Params(x.params, y.params, w)) return false;
    }
    return true;
  }

  bool Ent(const Entity &x, const Entity &y, const std::string &w) {
    if (x.type != y.type) return Fail(w + ": type \"" + x.type + "\" vs \"" + y.type + "\"");
    if (MapA(x.directive) != MapB(y.directive)) return Fail(w + ": directive index differs");
    return Params(x.params, y.params, w);
  }

  template <typename T, typename F>
  bool Table(const std::vector<T> &x, const std::vector<T> &y, const char *name, F each) {
    if (x.size() != y.size())
      return Fail(std::string(name) + ": " + std::to_string(x.size()) + " vs " + std::to_string(y.size()) + " entries");
    for (size_t i = 0; i < x.size(); ++i)
      if (!each(x[i], y[i], std::string(name) + "[" + std::to_string(i) + "]")) return false;
    return true;
  }

  bool Entities() {
    const SceneDescription &a = a_, &b = b_;
    if (!Ent(a.camera, b.camera, "camera")) return false;
    if (!SameAnim(a.camera.cameraToWorld, b.camera.cameraToWorld)) return Fail("camera: transform differs");
    if (a.camera.medium != b.camera.medium) return Fail("camera: medium differs");
    if (!SameAnim(a.worldToCamera, b.worldToCamera)) return Fail("worldToCamera differs");
    if (!Ent(a.sampler, b.sampler, "sampler") || !Ent(a.film, b.film, "film") ||
        !Ent(a.filter, b.filter, "filter") || !Ent(a.integrator, b.integrator, "integrator") ||
        !Ent(a.accelerator, b.accelerator, "accelerator"))
      return false;
    if (a.transformStartTime != b.transformStartTime || a.transformEndTime != b.transformEndTime)
      return Fail("TransformTimes differ");
    if (a.namedCoordinateSystems.size() != b.namedCoordinateSystems.size())
      return Fail("named coordinate systems differ");
    for (auto ia = a.namedCoordinateSystems.begin(), ib = b.namedCoordinateSystems.begin();
         ia != a.namedCoordinateSystems.end(); ++ia, ++ib)
      if (ia->first != ib->first || !SameMatrix(ia->second, ib->second))
        return Fail("named coordinate system \"" + ia->first + "\" differs");
    if (a.sawWorldEnd != b.sawWorldEnd) return Fail("WorldEnd presence differs");

    bool ok = Table(a.textures, b.textures, "textures", [&](const TextureEntity &x, const TextureEntity &y, const std::string &w) {
      if (!Ent(x, y, w)) return false;
      if (x.name != y.name || x.isFloat != y.isFloat) return Fail(w + ": name/kind differs");
      if (!SameMatrix(x.textureToWorld, y.textureToWorld)) return Fail(w + ": transform differs");
      return true;
    });
    ok = ok && Table(a.materials, b.materials, "materials", [&](const MaterialEntity &x, const MaterialEntity &y, const std::string &w) {
      if (!Ent(x, y, w)) return false;
      if (x.name != y.name || x.namedMaterial1 != y.namedMaterial1 || x.namedMaterial2 != y.namedMaterial2)
        return Fail(w + ": name or mix inputs differ");
      return true;
    });
    ok = ok && Table(a.media, b.media, "media", [&](const MediumEntity &x, const MediumEntity &y, const std::string &w) {
      if (!Ent(x, y, w)) return false;
      if (x.name != y.name || !SameMatrix(x.mediumToWorld, y.mediumToWorld)) return Fail(w + ": name/transform differs");
      return true;
    });
    ok = ok && Table(a.shapes, b.shapes, "shapes", [&](const ShapeEntity &x, const ShapeEntity &y, const std::string &w) {
      if (!Ent(x, y, w)) return false;
      if (!SameAnim(x.objectToWorld, y.objectToWorld)) return Fail(w + ": transform differs");
      if (x.reverseOrientation != y.reverseOrientation || x.material != y.material || x.areaLight != y.areaLight ||
          x.object != y.object || x.media.inside != y.media.inside || x.media.outside != y.media.outside)
        return Fail(w + ": graphics state differs");
      return true;
    });
    ok = ok && Table(a.lights, b.lights, "lights", [&](const LightEntity &x, const LightEntity &y, const std::string &w) {
      if (!Ent(x, y, w)) return false;
      if (!SameAnim(x.lightToWorld, y.lightToWorld)) return Fail(w + ": transform differs");
      if (x.isArea != y.isArea || x.outsideMedium != y.outsideMedium || x.lightGroup != y.lightGroup ||
          x.reverseOrientation != y.reverseOrientation || x.shapes != y.shapes || x.object != y.object)
        return Fail(w + ": state differs");
      return true;
    });
    ok = ok && Table(a.objects, b.objects, "objects", [&](const ObjectEntity &x, const ObjectEntity &y, const std::string &w) {
      if (x.name != y.name || x.shapes != y.shapes || MapA(x.directive) != MapB(y.directive))
        return Fail(w + ": differs");
      return true;
    });
    ok = ok && Table(a.instances, b.instances, "instances", [&](const InstanceEntity &x, const InstanceEntity &y, const std::string &w) {
      if (x.name != y.name || x.object != y.object || MapA(x.directive) != MapB(y.directive) ||
          !SameAnim(x.instanceToWorld, y.instanceToWorld))
        return Fail(w + ": differs");
      return true;
    });
    ok = ok && Table(a.diagnostics, b.diagnostics, "diagnostics", [&](const Diagnostic &x, const Diagnostic &y, const std::string &w) {
      if (x.severity != y.severity || x.message != y.message)
        return Fail(w + ": \"" + x.message + "\" vs \"" + y.message + "\"");
      return true;
    });
    return ok;
  }

  const SceneDescription &a_, &b_;
  std::vector<int> mapA_, mapB_;
};

}  // namespace

bool EquivalentScenes(const SceneDescription &a, const SceneDescription &b, std::string *why) {
  Comparer c(a, b);
  bool ok = c.Run();
  if (!ok && why) *why = c.why;
  return ok;
}

}  // namespace lsc
