// RenderPart: which part of a render an image holds (lsc-pbrt
// --sample-range, the farm workflow of README "Rendering on a cluster").
//
// A render is split in its integrator's natural unit: "samples" (sample
// indices of every pixel: path, volpath, bdpt, directlighting, whitted,
// ao), "chains" (mlt's Markov chains) or "iterations" (sppm). A part holds
// units [begin, end) of `total`; the sample i of pixel p of a part is the
// sample i of pixel p of the whole render (samplers are functions of (seed,
// pixel, index)), so parts add up to the whole. A part's image keeps its
// accumulators unnormalised (sums and filter weights), so merging is adding.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace lsc {

struct SampleRange {
  int64_t begin = 0, end = 0;  // [begin, end)
  int64_t Size() const { return end > begin ? end - begin : 0; }
  bool operator==(const SampleRange &o) const { return begin == o.begin && end == o.end; }
};

// What --sample-range asked for: explicit units [begin, end), or part
// `index` of `count` equal parts (resolved once the total is known).
struct SampleRangeRequest {
  bool active = false;
  bool byPart = false;
  SampleRange range;       // !byPart
  int64_t index = 0, count = 0;  // byPart: 0 <= index < count
  // Units of part `index` of `count` of `total`: [floor(index * total / count),
  // floor((index + 1) * total / count)) (parts differ by at most one unit).
  SampleRange Resolve(int64_t total) const;
};
// Parses "A:B" (0 <= A <= B) or "i/n" (0 <= i < n); false with *why.
bool ParseSampleRange(const std::string &text, SampleRangeRequest *out, std::string *why);

struct RenderPart {
  std::string unit;                 // "samples", "chains", "iterations"
  int64_t total = 0;                // units of the whole render
  std::vector<SampleRange> ranges;  // covered: sorted, disjoint, non-adjacent; empty = not a part
  bool IsPartial() const { return !ranges.empty(); }
  int64_t Covered() const;
  // The units of [0, total) no range covers.
  std::vector<SampleRange> Missing() const;
};

// "0:4", "0:4,8:12" (the EXR attribute lsc:sampleRanges) and back.
std::string FormatRanges(const std::vector<SampleRange> &ranges);
bool ParseRanges(const std::string &text, std::vector<SampleRange> *out);
// Sorts, and joins ranges that touch ([0,4) + [4,8) = [0,8)); overlaps are
// the caller's to refuse before.
std::vector<SampleRange> NormalizeRanges(std::vector<SampleRange> ranges);

}  // namespace lsc
