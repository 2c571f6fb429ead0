#include "parser/paramset.h"

#include <climits>
#include <cmath>
#include <unordered_set>

namespace lsc {

namespace {

struct TypeName {
  const char *name;
  ParamType type;
};
// Canonical names first (ParamTypeName returns the first match).
constexpr TypeName kTypeNames[] = {
    {"integer", ParamType::Integer}, {"float", ParamType::Float},
    {"point2", ParamType::Point2},   {"vector2", ParamType::Vector2},
    {"point3", ParamType::Point3},   {"vector3", ParamType::Vector3},
    {"normal", ParamType::Normal3},  {"bool", ParamType::Bool},
    {"string", ParamType::String},   {"texture", ParamType::Texture},
    {"rgb", ParamType::RGB},         {"xyz", ParamType::XYZ},
    {"blackbody", ParamType::Blackbody}, {"spectrum", ParamType::Spectrum},
    // pbrt-v3 synonyms
    {"point", ParamType::Point3},    {"vector", ParamType::Vector3},
    {"normal3", ParamType::Normal3}, {"color", ParamType::RGB},
};

// pbrt-v3 stores parameters in one list per C++ type; all spectrum forms
// share one list. A later parameter replaces an earlier one of the same
// name only within the same list.
int Category(ParamType t) { return IsSpectrumType(t) ? int(ParamType::RGB) : int(t); }

float ToFloat(double d) { return float(d); }
int ToInt(double d) {
  if (!(d >= double(INT_MIN) && d <= double(INT_MAX))) return 0;
  return int(d);
}

}  // namespace

const char *ParamTypeName(ParamType t) {
  for (const TypeName &n : kTypeNames)
    if (n.type == t) return n.name;
  return "?";
}

bool ParseParamType(std::string_view s, ParamType *t) {
  for (const TypeName &n : kTypeNames)
    if (s == n.name) {
      *t = n.type;
      return true;
    }
  return false;
}

bool IsSpectrumType(ParamType t) {
  return t == ParamType::RGB || t == ParamType::XYZ || t == ParamType::Blackbody ||
         t == ParamType::Spectrum;
}

void ParamSet::Add(Param p) {
  const int cat = Category(p.type);
  for (size_t i = 0; i < params_.size(); ++i) {
    if (params_[i].name == p.name && Category(params_[i].type) == cat) {
      params_.erase(params_.begin() + long(i));
      break;
    }
  }
  params_.push_back(std::move(p));
}

void ParamSet::AddAll(std::vector<Param> params) {
  if (params.empty()) return;
  if (params_.empty() && params.size() == 1) {
    params_.push_back(std::move(params[0]));
    return;
  }
  // Add() keeps, for each (name, kind), the last one added, in the order of
  // those last additions. Mark the last of each key, scanning backwards.
  std::vector<Param> all = std::move(params_);
  all.reserve(all.size() + params.size());
  for (Param &p : params) all.push_back(std::move(p));
  std::unordered_set<std::string> seen;
  seen.reserve(all.size());
  std::vector<char> keep(all.size(), 0);
  for (size_t i = all.size(); i-- > 0;) {
    std::string key = std::to_string(Category(all[i].type)) + ":" + all[i].name;
    keep[i] = seen.insert(std::move(key)).second;
  }
  params_.clear();
  for (size_t i = 0; i < all.size(); ++i)
    if (keep[i]) params_.push_back(std::move(all[i]));
}

const Param *ParamSet::Find(std::string_view name, ParamType type) const {
  for (const Param &p : params_)
    if (p.type == type && p.name == name) {
      p.lookedUp = true;
      return &p;
    }
  return nullptr;
}

const Param *ParamSet::FindAnyType(std::string_view name) const {
  for (const Param &p : params_)
    if (p.name == name) return &p;
  return nullptr;
}

const Param *ParamSet::FindSpectrum(std::string_view name) const {
  for (const Param &p : params_)
    if (IsSpectrumType(p.type) && p.name == name) {
      p.lookedUp = true;
      return &p;
    }
  return nullptr;
}

float ParamSet::GetFloat(std::string_view name, float def) const {
  const Param *p = Find(name, ParamType::Float);
  return p && !p->numbers.empty() ? ToFloat(p->numbers[0]) : def;
}

int ParamSet::GetInt(std::string_view name, int def) const {
  const Param *p = Find(name, ParamType::Integer);
  return p && !p->numbers.empty() ? ToInt(p->numbers[0]) : def;
}

bool ParamSet::GetBool(std::string_view name, bool def) const {
  const Param *p = Find(name, ParamType::Bool);
  return p && !p->bools.empty() ? bool(p->bools[0]) : def;
}

std::string ParamSet::GetString(std::string_view name, const std::string &def) const {
  const Param *p = Find(name, ParamType::String);
  return p && !p->strings.empty() ? p->strings[0] : def;
}

Vec2f ParamSet::GetPoint2(std::string_view name, Vec2f def) const {
  const Param *p = Find(name, ParamType::Point2);
  return p && p->numbers.size() >= 2 ? Vec2f(ToFloat(p->numbers[0]), ToFloat(p->numbers[1])) : def;
}

static Vec3f Get3(const ParamSet &ps, std::string_view name, ParamType t, Vec3f def) {
  const Param *p = ps.Find(name, t);
  return p && p->numbers.size() >= 3
             ? Vec3f(ToFloat(p->numbers[0]), ToFloat(p->numbers[1]), ToFloat(p->numbers[2]))
             : def;
}
Vec3f ParamSet::GetPoint3(std::string_view name, Vec3f def) const { return Get3(*this, name, ParamType::Point3, def); }
Vec3f ParamSet::GetVector3(std::string_view name, Vec3f def) const { return Get3(*this, name, ParamType::Vector3, def); }
Vec3f ParamSet::GetNormal3(std::string_view name, Vec3f def) const { return Get3(*this, name, ParamType::Normal3, def); }

std::vector<float> ParamSet::GetFloats(std::string_view name) const {
  std::vector<float> r;
  if (const Param *p = Find(name, ParamType::Float)) {
    r.reserve(p->numbers.size());
    for (double d : p->numbers) r.push_back(ToFloat(d));
  }
  return r;
}

std::vector<int> ParamSet::GetInts(std::string_view name) const {
  std::vector<int> r;
  if (const Param *p = Find(name, ParamType::Integer)) {
    r.reserve(p->numbers.size());
    for (double d : p->numbers) r.push_back(ToInt(d));
  }
  return r;
}

std::vector<std::string> ParamSet::GetStrings(std::string_view name) const {
  const Param *p = Find(name, ParamType::String);
  return p ? p->strings : std::vector<std::string>();
}

std::vector<Vec2f> ParamSet::GetPoint2s(std::string_view name) const {
  std::vector<Vec2f> r;
  if (const Param *p = Find(name, ParamType::Point2)) {
    r.reserve(p->numbers.size() / 2);
    for (size_t i = 0; i + 1 < p->numbers.size(); i += 2)
      r.emplace_back(ToFloat(p->numbers[i]), ToFloat(p->numbers[i + 1]));
  }
  return r;
}

static std::vector<Vec3f> Get3s(const ParamSet &ps, std::string_view name, ParamType t) {
  std::vector<Vec3f> r;
  if (const Param *p = ps.Find(name, t)) {
    r.reserve(p->numbers.size() / 3);
    for (size_t i = 0; i + 2 < p->numbers.size(); i += 3)
      r.emplace_back(ToFloat(p->numbers[i]), ToFloat(p->numbers[i + 1]), ToFloat(p->numbers[i + 2]));
  }
  return r;
}
std::vector<Vec3f> ParamSet::GetPoint3s(std::string_view name) const { return Get3s(*this, name, ParamType::Point3); }
std::vector<Vec3f> ParamSet::GetVector3s(std::string_view name) const { return Get3s(*this, name, ParamType::Vector3); }
std::vector<Vec3f> ParamSet::GetNormal3s(std::string_view name) const { return Get3s(*this, name, ParamType::Normal3); }

std::vector<const Param *> ParamSet::Unused() const {
  std::vector<const Param *> r;
  for (const Param &p : params_)
    if (!p.lookedUp) r.push_back(&p);
  return r;
}

void ParamSet::MarkAllUsed() const {
  for (const Param &p : params_) p.lookedUp = true;
}

}  // namespace lsc
