#include "parser/span_edit.h"

#include <algorithm>

namespace lsc {

void SpanEditor::Delete(const SourceSpan &s, bool removeBlankLine) {
  edits_.push_back(Edit{s.file, s.begin, s.end, std::string(), removeBlankLine, edits_.size()});
}

void SpanEditor::Replace(const SourceSpan &s, std::string text) {
  edits_.push_back(Edit{s.file, s.begin, s.end, std::move(text), false, edits_.size()});
}

void SpanEditor::Insert(int file, uint32_t offset, std::string text) {
  edits_.push_back(Edit{file, offset, offset, std::move(text), false, edits_.size()});
}

bool SpanEditor::Apply(std::map<int, std::string> *result, std::string *error) const {
  auto fail = [&](const std::string &w) {
    if (error) *error = w;
    return false;
  };
  result->clear();
  std::map<int, std::vector<Edit>> perFile;
  for (const Edit &e : edits_) {
    if (e.file < 0 || e.file >= files_.Count()) return fail("edit refers to no source file");
    const std::string &t = files_.Get(e.file).text;
    if (e.begin > e.end || e.end > t.size()) return fail("edit span out of range in " + files_.Get(e.file).displayName);
    perFile[e.file].push_back(e);
  }
  for (auto &entry : perFile) {
    const int file = entry.first;
    std::vector<Edit> &edits = entry.second;
    const std::string &text = files_.Get(file).text;
    std::stable_sort(edits.begin(), edits.end(), [](const Edit &a, const Edit &b) {
      if (a.begin != b.begin) return a.begin < b.begin;
      // Inserts (empty spans) before a deletion starting at the same byte.
      return (a.end - a.begin) < (b.end - b.begin);
    });
    for (size_t i = 1; i < edits.size(); ++i) {
      const Edit &p = edits[i - 1], &c = edits[i];
      const bool pEmpty = p.begin == p.end, cEmpty = c.begin == c.end;
      if (c.begin < p.end && !(pEmpty || cEmpty))
        return fail("overlapping edits in " + files_.Get(file).displayName + " at bytes " +
                    std::to_string(c.begin) + ".." + std::to_string(p.end));
      if (cEmpty && c.begin > p.begin && c.begin < p.end)
        return fail("insert inside an edited span in " + files_.Get(file).displayName);
    }
    // Bytes covered by deletions (for the blank-line test).
    auto deleted = [&](size_t pos) {
      for (const Edit &e : edits)
        if (e.text.empty() && e.begin <= pos && pos < e.end) return true;
      return false;
    };
    auto blank = [&](size_t from, size_t to) {  // [from, to) only spaces/tabs/CR or deleted
      for (size_t p = from; p < to; ++p) {
        char ch = text[p];
        if (ch == ' ' || ch == '\t' || ch == '\r') continue;
        if (deleted(p)) continue;
        return false;
      }
      return true;
    };
    // Expand line-removing deletions.
    std::vector<Edit> expanded = edits;
    for (Edit &e : expanded) {
      if (!e.removeBlankLine || !e.text.empty()) continue;
      size_t ls = e.begin;
      while (ls > 0 && text[ls - 1] != '\n') --ls;
      size_t le = e.end;
      while (le < text.size() && text[le] != '\n') ++le;
      if (!blank(ls, e.begin) || !blank(e.end, le)) continue;
      if (le < text.size()) {
        e.begin = uint32_t(ls);
        e.end = uint32_t(le + 1);  // the line break too
      } else if (ls > 0) {
        e.begin = uint32_t(ls - 1);  // last line: take the preceding line break
        e.end = uint32_t(le);
      } else {
        e.begin = 0;
        e.end = uint32_t(le);
      }
    }
    std::stable_sort(expanded.begin(), expanded.end(),
                     [](const Edit &a, const Edit &b) { return a.begin < b.begin; });
    // Apply in order; expanded deletions may now overlap each other (two
    // statements on one line): merge by never going backwards.
    std::string out;
    out.reserve(text.size());
    size_t pos = 0;
    for (const Edit &e : expanded) {
      size_t b = std::max<size_t>(e.begin, pos);
      if (b > pos) out.append(text, pos, b - pos);
      out += e.text;
      pos = std::max<size_t>(pos, e.end);
      pos = std::max(pos, b);
    }
    out.append(text, pos, std::string::npos);
    (*result)[file] = std::move(out);
  }
  return true;
}

}  // namespace lsc
