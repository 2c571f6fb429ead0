#include "film/render_part.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>

namespace lsc {
namespace {

bool ParseCount(const std::string &s, int64_t *v) {
  if (s.empty() || s[0] == '-' || s[0] == '+') return false;
  char *end = nullptr;
  errno = 0;
  long long x = std::strtoll(s.c_str(), &end, 10);
  if (errno || *end || x < 0) return false;
  *v = x;
  return true;
}

}  // namespace

SampleRange SampleRangeRequest::Resolve(int64_t total) const {
  if (!byPart) return range;
  // 128-bit products: total * count fits easily, but stay exact anyway.
  auto at = [&](int64_t i) { return int64_t((__int128)i * total / count); };
  return {at(index), at(index + 1)};
}

bool ParseSampleRange(const std::string &text, SampleRangeRequest *out, std::string *why) {
  SampleRangeRequest r;
  r.active = true;
  size_t colon = text.find(':'), slash = text.find('/');
  if (colon != std::string::npos && slash == std::string::npos) {
    if (!ParseCount(text.substr(0, colon), &r.range.begin) || !ParseCount(text.substr(colon + 1), &r.range.end) ||
        r.range.end < r.range.begin) {
      *why = "expects A:B with 0 <= A <= B (units [A, B)) or i/n (part i of n, 0 <= i < n), got '" + text + "'";
      return false;
    }
  } else if (slash != std::string::npos && colon == std::string::npos) {
    r.byPart = true;
    if (!ParseCount(text.substr(0, slash), &r.index) || !ParseCount(text.substr(slash + 1), &r.count) ||
        r.count < 1 || r.index >= r.count) {
      *why = "expects i/n with 0 <= i < n (part i of n equal parts), or A:B, got '" + text + "'";
      return false;
    }
  } else {
    *why = "expects A:B (units [A, B)) or i/n (part i of n), got '" + text + "'";
    return false;
  }
  *out = r;
  return true;
}

int64_t RenderPart::Covered() const {
  int64_t n = 0;
  for (const SampleRange &r : ranges) n += r.Size();
  return n;
}

std::vector<SampleRange> RenderPart::Missing() const {
  std::vector<SampleRange> missing;
  int64_t at = 0;
  for (const SampleRange &r : NormalizeRanges(ranges)) {
    if (r.begin > at) missing.push_back({at, std::min(r.begin, total)});
    at = std::max(at, r.end);
  }
  if (at < total) missing.push_back({at, total});
  return missing;
}

std::string FormatRanges(const std::vector<SampleRange> &ranges) {
  std::string s;
  for (size_t i = 0; i < ranges.size(); ++i) {
    if (i) s += ',';
    s += std::to_string(ranges[i].begin);
    s += ':';
    s += std::to_string(ranges[i].end);
  }
  return s;
}

bool ParseRanges(const std::string &text, std::vector<SampleRange> *out) {
  out->clear();
  size_t at = 0;
  while (at < text.size()) {
    size_t comma = text.find(',', at);
    std::string one = text.substr(at, comma == std::string::npos ? std::string::npos : comma - at);
    size_t colon = one.find(':');
    SampleRange r;
    if (colon == std::string::npos || !ParseCount(one.substr(0, colon), &r.begin) ||
        !ParseCount(one.substr(colon + 1), &r.end) || r.end < r.begin)
      return false;
    out->push_back(r);
    if (comma == std::string::npos) return true;
    at = comma + 1;
  }
  return false;  // empty, or a trailing comma
}

std::vector<SampleRange> NormalizeRanges(std::vector<SampleRange> ranges) {
  std::sort(ranges.begin(), ranges.end(),
            [](const SampleRange &a, const SampleRange &b) { return a.begin != b.begin ? a.begin < b.begin : a.end < b.end; });
  std::vector<SampleRange> out;
  for (const SampleRange &r : ranges) {
    if (!out.empty() && r.begin <= out.back().end) out.back().end = std::max(out.back().end, r.end);
    else out.push_back(r);
  }
  return out;
}

}  // namespace lsc
