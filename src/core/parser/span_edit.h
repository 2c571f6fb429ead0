// SpanEditor: byte-exact edits of scene files through SourceSpans.
//
// The scene rewriter collects edits (delete a span, replace a span with new
// text, insert text at a position) against the files of one parse and then
// asks for the new texts. Every byte outside the edited spans is kept.
// Edits of one file must not overlap (inserts at the same position are
// applied in the order they were added); Apply reports overlaps as errors.
//
// Deleting a whole statement usually should not leave an empty line behind:
// with removeBlankLine, when the bytes left on the span's
// first and last lines (outside this and other deletions) are only spaces
// and tabs, the whole line range is removed, including the line break that
// ends it (or, for the last line of a file without a final line break, the
// one before it). A comment on the same line keeps the line.
#pragma once
#include <map>
#include <string>
#include <vector>

#include "parser/source.h"

namespace lsc {

class SpanEditor {
 public:
  explicit SpanEditor(const SourceFiles &files) : files_(files) {}

  void Delete(const SourceSpan &span, bool removeBlankLine = false);
  // Deletes and removes the line if it becomes blank (the usual choice for
  // whole statements).
  void DeleteStatement(const SourceSpan &span) { Delete(span, true); }
  void Replace(const SourceSpan &span, std::string text);
  // Inserts text before the byte at offset (== file size appends).
  void Insert(int file, uint32_t offset, std::string text);

  bool Empty() const { return edits_.empty(); }
  // Applies all edits. Returns file index -> new full text for every file
  // that has at least one edit. On an invalid span or overlapping edits
  // returns false and sets *error (if given).
  bool Apply(std::map<int, std::string> *result, std::string *error = nullptr) const;

 private:
  struct Edit {
    int file;
    uint32_t begin, end;
    std::string text;
    bool removeBlankLine;
    size_t order;
  };
  const SourceFiles &files_;
  std::vector<Edit> edits_;
};

}  // namespace lsc
