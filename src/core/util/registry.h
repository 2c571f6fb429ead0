// A registry of plugins by scene-file name ("sphere", "matte", "path", ...),
// one per plugin kind. Plugins register themselves from their own .cpp file:
//
//   LSC_REGISTER_PLUGIN(IntegratorRegistry, "path", CreatePathIntegrator);
//
// so adding a plugin never means editing a central if/else chain.
#pragma once
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace lsc {

template <typename Factory, typename Tag = Factory>
class Registry {
 public:
  static Registry &Instance() {
    static Registry r;  // function-local: safe from static-initialisation order
    return r;
  }
  bool Register(const std::string &name, Factory f) {
    return factories_.emplace(name, std::move(f)).second;
  }
  const Factory *Find(std::string_view name) const {
    auto it = factories_.find(std::string(name));
    return it == factories_.end() ? nullptr : &it->second;
  }
  std::vector<std::string> Names() const {
    std::vector<std::string> n;
    for (auto &kv : factories_) n.push_back(kv.first);
    return n;
  }

 private:
  std::map<std::string, Factory> factories_;
};

#define LSC_REGISTRY_CONCAT2(a, b) a##b
#define LSC_REGISTRY_CONCAT(a, b) LSC_REGISTRY_CONCAT2(a, b)
#define LSC_REGISTER_PLUGIN(RegistryType, name, factory)                              \
  static const bool LSC_REGISTRY_CONCAT(lscRegistered_, __COUNTER__) =               \
      RegistryType::Instance().Register(name, factory)

}  // namespace lsc
