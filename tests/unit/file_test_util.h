// Files in tests: a temporary directory removed at the end of its scope, a
// file's bytes, and the temporaries an atomic write must not leave behind.
#pragma once
#include <stdlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace lsc::test {

inline std::string ReadFileBytes(const std::filesystem::path &path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

// Temporaries of atomic writes (util/atomic_file.h: "<path>.tmp.<host>.<pid>") in dir.
inline int CountAtomicTempFiles(const std::filesystem::path &dir) {
  int n = 0;
  for (auto &e : std::filesystem::directory_iterator(dir))
    n += e.path().filename().string().find(".tmp.") != std::string::npos;
  return n;
}

// A fresh directory /tmp/<prefix>_XXXXXX, removed with everything in it.
struct ScopedTempDir {
  std::filesystem::path path;
  explicit ScopedTempDir(const std::string &prefix) {
    std::string tmpl = "/tmp/" + prefix + "_XXXXXX";
    path = mkdtemp(tmpl.data());
  }
  ~ScopedTempDir() { std::filesystem::remove_all(path); }
  ScopedTempDir(const ScopedTempDir &) = delete;
  ScopedTempDir &operator=(const ScopedTempDir &) = delete;
  std::string operator/(const std::string &name) const { return (path / name).string(); }
  bool HasTempFiles() const { return CountAtomicTempFiles(path) > 0; }
};

}  // namespace lsc::test
