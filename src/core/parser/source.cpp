#include "parser/source.h"

#include <algorithm>

namespace lsc {

SourceSpan SourceSpan::Join(const SourceSpan &o) const {
  if (o.file != file) return *this;
  SourceSpan r = begin <= o.begin ? *this : o;
  r.end = std::max(end, o.end);
  return r;
}

std::string SourceFiles::Location(const SourceSpan &s) const {
  if (s.file < 0 || s.file >= Count()) return "<unknown>";
  return Get(s.file).displayName + ":" + std::to_string(s.line) + ":" + std::to_string(s.column);
}

std::string_view SourceFiles::Text(const SourceSpan &s) const {
  if (s.file < 0 || s.file >= Count()) return {};
  const std::string &t = Get(s.file).text;
  if (s.begin > t.size() || s.end > t.size() || s.end < s.begin) return {};
  return std::string_view(t).substr(s.begin, s.end - s.begin);
}

}  // namespace lsc
