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

std::vector<LightGroup> BuildLightGroups(const SceneDescription &desc, std::vector<Diagnostic> *diagnostics) {
  std::vector<LightGroup> groups;
  std::map<std::string, int> byName;      // channel-safe name -> group
  std::map<std::string, int> byUserName;  // "string lightgroup" as written -> group
  std::map<int, std::string> userNameOf;  // group -> as written (user-named groups)
  for (size_t i = 0; i < desc.lights.size(); ++i) {
    const LightEntity &l = desc.lights[i];
    std::string name;
    if (!l.lightGroup.empty()) {
      if (auto it = byUserName.find(l.lightGroup); it != byUserName.end()) {
        groups[size_t(it->second)].lights.push_back(int(i));
        continue;
      }
      // "a b", "a_b" and "a.b" are different groups with the same
      // channel-safe name: the later ones get "_2", "_3", ... and a warning,
      // instead of being merged into one layer.
      const std::string safe = ChannelSafeName(l.lightGroup);
      name = safe;
      for (int k = 2; byName.count(name); ++k) name = safe + "_" + std::to_string(k);
      if (name != safe && diagnostics) {
        auto taken = byName.find(safe);
        std::string other = userNameOf.count(taken->second) ? "\"" + userNameOf[taken->second] + "\"" : "another group";
        diagnostics->push_back({Diagnostic::Severity::Warning, l.span,
                                "light group \"" + l.lightGroup + "\" is written as layer \"" + name +
                                    "\": its channel-safe name \"" + safe + "\" (letters, digits, '_' and '-') is "
                                    "taken by light group " + other});
      }
      byUserName[l.lightGroup] = int(groups.size());
      userNameOf[int(groups.size())] = l.lightGroup;
    } else {
      std::string stem = "scene";
      if (l.span.file >= 0 && l.span.file < desc.files.Count()) {
        const SourceFile &f = desc.files.Get(l.span.file);
        std::string path = f.displayName.empty() ? f.path : f.displayName;
        stem = std::filesystem::path(path).stem().string();
      }
      name = ChannelSafeName("light" + std::to_string(i) + "_" + stem + "_L" + std::to_string(l.span.line));
    }
    // A generated name must not merge into any other group.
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
