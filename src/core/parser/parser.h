// pbrt-v3 scene parsing: tokenizer + directive parser + graphics state.
#pragma once
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "parser/scene_description.h"

namespace lsc {

// Thrown for malformed input. what() is the full message,
// "file:line:col: error: <what> (got '<token>')".
class ParseError : public std::runtime_error {
 public:
  ParseError(const std::string &fullMessage, SourceSpan span)
      : std::runtime_error(fullMessage), span_(span) {}
  const SourceSpan &Span() const { return span_; }

 private:
  SourceSpan span_;
};

struct ParseOptions {
  // Limits that keep malformed or hostile input from exhausting memory.
  size_t maxIncludeDepth = 64;
  size_t maxFileBytes = size_t(4) << 30;   // per file (spans are 32-bit: capped at 4 GiB - 1)
  size_t maxTotalBytes = size_t(16) << 30; // all files together (a file Included many times counts each time)
  // pbrt-v3 (mmp/pbrt-v3 at 13d871f) keeps the named-material map in the
  // graphics state, so a MakeNamedMaterial inside AttributeBegin/End is
  // forgotten at AttributeEnd. false keeps named materials global instead.
  bool scopedNamedMaterials = true;
  // Files to read from memory instead of the disk, by path (compared as
  // absolute, lexically normal paths): the LSC parses its rewritten scene
  // before it writes it.
  std::map<std::string, std::string> fileOverrides;
};

// Parses one or more top-level files in order into one scene (as pbrt-v3 does
// with several files on its command line). path "-" reads standard input.
std::unique_ptr<SceneDescription> ParseFiles(const std::vector<std::string> &paths,
                                             const ParseOptions &opts = {});
// Parses text held in memory; displayName is used in messages and
// searchDirectory resolves Include and asset paths.
std::unique_ptr<SceneDescription> ParseString(const std::string &text,
                                              const std::string &displayName,
                                              const std::string &searchDirectory,
                                              const ParseOptions &opts = {});

// Prints the scene back in normalized pbrt-v3 syntax (--cat): one directive
// per line, Include expanded, numbers printed so they re-parse exactly.
std::string FormatScene(const SceneDescription &scene);
// The same, letting `rewrite` replace statements: when it returns true the
// Directive it filled is printed instead of the original (--toply prints
// trianglemesh shapes as plymesh).
using DirectiveRewrite = std::function<bool(const Directive &original, Directive *replacement)>;
std::string FormatScene(const SceneDescription &scene, const DirectiveRewrite &rewrite);

}  // namespace lsc
