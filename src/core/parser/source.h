// Source files and byte-exact spans into them. Every token and directive of a
// parsed scene carries a SourceSpan so that the scene rewriter can replace or
// delete exactly one statement (or one parameter) and keep every other byte.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lsc {

struct SourceSpan {
  int file = -1;           // index into SourceFiles::files; -1 = synthetic (no source)
  uint32_t begin = 0;      // byte offset of the first byte
  uint32_t end = 0;        // byte offset one past the last byte
  int line = 0;            // 1-based line of `begin`
  int column = 0;          // 1-based column (in bytes) of `begin`
  bool Valid() const { return file >= 0; }
  // Smallest span covering both (same file required; returns *this otherwise).
  SourceSpan Join(const SourceSpan &o) const;
};

struct SourceFile {
  std::string path;        // as opened (resolved against the search directory)
  std::string displayName; // as written in the scene / on the command line
  std::string text;        // full contents, never modified
  int includedFrom = -1;   // file index of the includer, -1 for a top-level file
  SourceSpan includeSpan;  // the Include statement that pulled this file in
};

// All files a scene was read from, shared by every span.
class SourceFiles {
 public:
  int Add(SourceFile f) { files_.push_back(std::move(f)); return int(files_.size()) - 1; }
  const SourceFile &Get(int i) const { return files_[size_t(i)]; }
  int Count() const { return int(files_.size()); }
  // "file:line:column" for messages.
  std::string Location(const SourceSpan &s) const;
  // The exact bytes a span covers.
  std::string_view Text(const SourceSpan &s) const;

 private:
  std::vector<SourceFile> files_;
};

}  // namespace lsc
