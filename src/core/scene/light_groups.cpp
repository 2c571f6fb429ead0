#include "scene/light_groups.h"

#include <filesystem>
#include <map>

namespace lsc {

std::string ChannelSafeName(const std::string &s) {
  std::string out;
  for (char c : s) {
    bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
    out += ok ? c : '_';
  }
  // push_back, not out = "_": g++ 12 -O3 reports a false -Wrestrict on the
  // inlined string assignment (GCC bug 105329).
  if (out.empty()) out.push_back('_');
  return out;
}

std::vector<LightGroup> BuildLightGroups(const SceneDescription &desc) {
  std::vector<LightGroup> groups;
  std::map<std::string, int> byName;
  for (size_t i = 0; i < desc.lights.size(); ++i) {
    const LightEntity &l = desc.lights[i];
    std::string name;
    if (!l.lightGroup.empty()) {
      name = ChannelSafeName(l.lightGroup);
    } else {
      std::string stem = "scene";
      if (l.span.file >= 0 && l.span.file < desc.files.Count()) {
        const SourceFile &f = desc.files.Get(l.span.file);
        std::string path = f.displayName.empty() ? f.path : f.displayName;
        stem = std::filesystem::path(path).stem().string();
      }
      name = ChannelSafeName("light" + std::to_string(i) + "_" + stem + "_L" + std::to_string(l.span.line));
    }
    // A generated name must not merge into a user-named group.
    if (l.lightGroup.empty())
      while (byName.count(name)) name += "_";
    auto it = byName.find(name);
    if (it == byName.end()) {
      it = byName.emplace(name, int(groups.size())).first;
      groups.push_back({name, {}});
    }
    groups[size_t(it->second)].lights.push_back(int(i));
  }
  return groups;
}

std::vector<int> LightGroupIndexOfLights(const std::vector<LightGroup> &groups, size_t numLights) {
  std::vector<int> idx(numLights, -1);
  for (size_t g = 0; g < groups.size(); ++g)
    for (int l : groups[g].lights)
      if (l >= 0 && size_t(l) < numLights) idx[size_t(l)] = int(g);
  return idx;
}

}  // namespace lsc
