// Typed parameter lists ("float fov" [45] ...) exactly as written, with spans.
// Lookups are typed like pbrt-v3's: a parameter declared with another type is
// not found (and is later reported as unused). Later duplicates of a name
// replace earlier ones of the same kind (pbrt-v3 keeps one list per kind:
// all spectrum forms rgb/xyz/blackbody/spectrum are one kind; "float Kd"
// and "rgb Kd" coexist and one of them ends up unused).
#pragma once
#include <string>
#include <string_view>
#include <vector>

#include "math/vecmath.h"
#include "parser/source.h"

namespace lsc {

enum class ParamType : uint8_t {
  Integer, Float, Point2, Vector2, Point3, Vector3, Normal3, Bool, String, Texture,
  RGB, XYZ, Blackbody, Spectrum
};
// Canonical pbrt-v3 name ("point3", "normal", ...) for printing.
const char *ParamTypeName(ParamType t);
// Parses a declared type name, accepting pbrt-v3's synonyms
// (point == point3, vector == vector3, normal == normal3, color == rgb).
bool ParseParamType(std::string_view s, ParamType *t);
bool IsSpectrumType(ParamType t);  // rgb, xyz, blackbody, spectrum

struct Param {
  ParamType type = ParamType::Float;
  std::string typeName;              // as written ("color", "point", ...)
  std::string name;
  std::vector<double> numbers;       // numeric types (and spectrum given inline)
  std::vector<std::string> strings;  // string, texture, spectrum given as file/named
  std::vector<bool> bools;
  SourceSpan span;       // from the opening quote of the declaration to the end of the values
  SourceSpan declSpan;   // the quoted "type name"
  SourceSpan valueSpan;  // the value list, brackets included when present
  int texture = -1;      // for type Texture: index into SceneDescription::textures (-1: unresolved)
  // pbrt-v3 keeps float and spectrum textures in two maps and looks the name
  // up in the one the consumer wants. The parser resolves both against the
  // texture scope current at the directive; `texture` is the spectrum one
  // when it exists, else the float one. Use SceneDescription::FindTexture.
  int floatTexture = -1, spectrumTexture = -1;
  mutable bool lookedUp = false;
};

class ParamSet {
 public:
  // Adds p; a parameter of the same name and kind replaces the earlier one (pbrt-v3).
  void Add(Param p);
  // Adds all of `params` in order, as that many Add() calls would, in
  // linear time (a statement with 80,000 parameters took 21 s with Add).
  void AddAll(std::vector<Param> params);
  bool Empty() const { return params_.empty(); }
  const std::vector<Param> &Items() const { return params_; }
  std::vector<Param> &MutableItems() { return params_; }

  // Finds a parameter of this name and type and marks it as used.
  const Param *Find(std::string_view name, ParamType type) const;
  // Finds a parameter of this name, any type (does not mark it used).
  const Param *FindAnyType(std::string_view name) const;
  bool Has(std::string_view name) const { return FindAnyType(name) != nullptr; }

  float GetFloat(std::string_view name, float def) const;
  int GetInt(std::string_view name, int def) const;
  bool GetBool(std::string_view name, bool def) const;
  std::string GetString(std::string_view name, const std::string &def) const;
  Vec2f GetPoint2(std::string_view name, Vec2f def) const;
  Vec3f GetPoint3(std::string_view name, Vec3f def) const;
  Vec3f GetVector3(std::string_view name, Vec3f def) const;
  Vec3f GetNormal3(std::string_view name, Vec3f def) const;
  std::vector<float> GetFloats(std::string_view name) const;
  std::vector<int> GetInts(std::string_view name) const;
  std::vector<std::string> GetStrings(std::string_view name) const;
  std::vector<Vec2f> GetPoint2s(std::string_view name) const;
  std::vector<Vec3f> GetPoint3s(std::string_view name) const;
  std::vector<Vec3f> GetVector3s(std::string_view name) const;
  std::vector<Vec3f> GetNormal3s(std::string_view name) const;
  // "texture" parameter: the index into SceneDescription::textures, or -1.
  const Param *GetTexture(std::string_view name) const { return Find(name, ParamType::Texture); }
  // Any spectrum-typed parameter of this name (rgb/xyz/blackbody/spectrum).
  const Param *FindSpectrum(std::string_view name) const;

  // Parameters never looked up: pbrt-v3 warns 'Parameter "x" not used'.
  std::vector<const Param *> Unused() const;
  void MarkAllUsed() const;

 private:
  std::vector<Param> params_;
};

}  // namespace lsc
