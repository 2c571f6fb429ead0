#include "image/oiio_module.h"

#include <dlfcn.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <mutex>

namespace lsc {
namespace {

#ifndef LSC_OIIO_MODULE_NAME
#define LSC_OIIO_MODULE_NAME "lsc_oiio.so"
#endif

std::atomic<const LscOiioApi *> gApi{nullptr};

std::string ExecutableDir() {
  std::error_code ec;
  std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return exe.parent_path().string();
}

}  // namespace

std::vector<std::string> OiioModuleCandidates() {
  if (const char *env = std::getenv("LSC_OIIO_MODULE"); env && *env) return {env};
  std::vector<std::string> paths;
  std::string dir = ExecutableDir();
  if (!dir.empty()) paths.push_back(dir + "/" + LSC_OIIO_MODULE_NAME);
#ifdef LSC_OIIO_MODULE_BUILD_PATH
  if (paths.empty() || paths.back() != LSC_OIIO_MODULE_BUILD_PATH) paths.push_back(LSC_OIIO_MODULE_BUILD_PATH);
#endif
  return paths;
}

bool OiioModuleLoaded() { return gApi.load() != nullptr; }

const LscOiioApi *OiioModule(std::string *error) {
  if (const LscOiioApi *api = gApi.load(std::memory_order_acquire)) return api;
  static std::mutex mutex;
  static bool tried = false;
  static std::string failure;
  std::lock_guard<std::mutex> lock(mutex);
  if (const LscOiioApi *api = gApi.load()) return api;
  if (!tried) {
    tried = true;
    std::vector<std::string> paths = OiioModuleCandidates();
    std::string why;
    for (const std::string &path : paths) {
      std::error_code ec;
      if (!std::filesystem::exists(path, ec)) {
        why += "\n  " + path + ": no such file";
        continue;
      }
      void *handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (!handle) {
        const char *e = dlerror();
        why += "\n  " + path + ": " + (e ? e : "dlopen failed");
        continue;
      }
      auto entry = reinterpret_cast<LscOiioEntryPoint>(dlsym(handle, LSC_OIIO_ENTRY_POINT));
      const LscOiioApi *api = entry ? entry() : nullptr;
      if (!api) {
        why += "\n  " + path + ": no " LSC_OIIO_ENTRY_POINT "() in it";
        dlclose(handle);
        continue;
      }
      if (api->abiVersion != LSC_OIIO_ABI_VERSION) {
        why += "\n  " + path + ": interface version " + std::to_string(api->abiVersion) + ", expected " +
               std::to_string(LSC_OIIO_ABI_VERSION) + " (stale build?)";
        dlclose(handle);
        continue;
      }
      gApi.store(api, std::memory_order_release);  // the module stays loaded
      return api;
    }
    if (paths.empty()) why = "\n  (no candidate path: set LSC_OIIO_MODULE)";
    failure = "cannot load the OpenImageIO module " LSC_OIIO_MODULE_NAME " (set LSC_OIIO_MODULE to its path):" + why;
  }
  if (error) *error = failure;
  return nullptr;
}

}  // namespace lsc
