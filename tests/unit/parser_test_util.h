// Helpers shared by the parser tests.
#pragma once
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

#include "parser/parser.h"

namespace lsc::parser_test {

// Parses text; returns the ParseError message, or "<no error>".
inline std::string ErrorOf(const std::string &text, const std::string &name = "t.pbrt",
                           const std::string &dir = "", const ParseOptions &opts = {}) {
  try {
    ParseString(text, name, dir, opts);
  } catch (const ParseError &e) {
    return e.what();
  }
  return "<no error>";
}

inline bool StartsWith(const std::string &s, const std::string &p) { return s.compare(0, p.size(), p) == 0; }
inline bool Contains(const std::string &s, const std::string &p) { return s.find(p) != std::string::npos; }

// A fresh directory under the system temp dir, removed at scope exit.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string &tag) {
    path = std::filesystem::temp_directory_path() /
           ("lsc_parser_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  std::string Write(const std::string &rel, const std::string &text) const {
    std::filesystem::path p = path / rel;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p, std::ios::binary) << text;
    return p.string();
  }
};

}  // namespace lsc::parser_test
