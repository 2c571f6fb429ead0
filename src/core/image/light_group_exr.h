// Light-group EXR: one multi-layer OpenEXR file holding the beauty and every
// light group of a render, so the LSC can be re-run without re-rendering and
// independent renders of the same scene can be merged.
//
// Channels (all scanline, one part):
//   R, G, B                    beauty = sum of all groups (normalised)
//   <group>.R, .G, .B          each group's normalised radiance
//   halfA.<group>.R ...        optional: the two independent half-sample
//   halfB.<group>.R ...        estimates (even / odd sample index)
// OpenEXR keeps channels sorted by name inside the file; readers (OIIO, Nuke)
// regroup them by the prefix before the last '.', so each group appears as
// a layer "<group>" (Nuke, OIIO) or as a pass "<group>" of an unnamed layer
// (Blender). ReadLightGroupExr never relies on channel order: it looks
// channels up by name and takes the group order from "lsc:groups".
//
// Metadata:
//   lsc:format      "lightgroups-1"
//   lsc:spp         int       samples per pixel of the whole render
//   lsc:halfSpp     int[2]    samples per pixel of halfA and halfB
//   lsc:seed        string    the render seed (decimal; EXR has no 64-bit int)
//   lsc:groups      string[]  group names, in group-index order
//   lsc:groupLights string[]  per group, the light indices ("0 4 7")
//   lsc:halves      int       1 or 2 (2 when halfA/halfB layers are present)
//   lsc:sceneHash   string    identifies the scene (ExrWriteOptions::sceneHash)
//
// Pixel types: float by default for groups, halves and beauty. The LSC fits
// scales to differences between nearly equal images, and group values span
// many orders of magnitude (a dim group next to the sun); half float's 11-bit
// mantissa (~1e-3 relative) is at the level of the LSC's 2% relL1 budget
// summed over hundreds of groups, so half is an explicit opt-in for storage.
//
// Windows: data window = the LightGroupImage (crop), placed at
// (originX, originY) inside the display window fullWidth x fullHeight.
//
// Merging independent renders (same scene, same groups): for every channel
//   value = sum_i(v_i * w_i) / sum_i(w_i),   w_i = lsc:spp of render i
// (for halfA/halfB channels w_i = that half's lsc:halfSpp). This is exact for
// a box filter and the standard approximation otherwise (the per-pixel
// filter-weight sums are proportional to spp up to noise).
//
// Memory: writing and reading stream row chunks: no second full-size copy.
// Extra memory = one chunk of interleaved float rows (~8 MiB, at least one
// row) + OpenEXR's line buffers, about 2 x threads x (rows per compression
// block) x (bytes per row, all channels) x 2. Measured (bench_exr_write_memory,
// 100 groups, 1920x1080, film 2381 MiB): "zips" +29 MiB write / +32 MiB read;
// "zip" (16-row blocks) +296 MiB / +299 MiB.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "film/light_group_image.h"

namespace lsc {

// What lsc writes its EXRs with: "zips" (lossless, one scanline per block:
// as small as "zip" on render noise but OpenEXR's per-block buffers are 16x
// smaller, see Memory above) at zlib level 1. A render's light groups
// make files of many float channels, and at zlib's default level their
// compression was a fifth of a short many-light render's CPU time
// (luxballs33, 33 groups, 400x300, 8 spp: libz 22 % of the profile).
// Level 1, measured on that file (102 float channels, 2 threads): 0.57-0.61
// CPU s to write instead of 0.74-0.78, 16.7 MB instead of 15.6 (+7 %);
// "zip:1" 0.60-0.67 s; "none" 0.05 s but 49 MB. The level is not part of
// the file: every reader (OpenEXR, OpenImageIO, Nuke, Blender) decodes it
// as any ZIPS file.
inline constexpr const char *kExrCompression = "zips:1";

// The default: kExrCompression when it pays, else none. Before the header
// is written, a probe compresses rows spread over the image (1 in 32, at
// least 4; for a banded render over its first band) as kExrCompression
// would, in memory; unless that makes them at least kExrAutoMinSaving
// smaller the file is written uncompressed. Render noise in the mantissas
// of float channels is what makes a many-group file: luxballs33 (33 groups,
// 102 float channels, 400x300) at 32 spp is 42.0 MB with zips:1 against
// 49.0 MB uncompressed (-14 %; at 128 spp -3.5 %), and zips:1 costs 1.2
// CPU s there (zlib, ~40 MB/s per thread), 15 % of the render's CPU time,
// to save 7 MB. Files with dark or local groups stay compressed: the same
// scene at 8 spp -49 %, fish100 -68 %, dragon50 -62 %, balls_extra -68 %,
// the refs cornell box -50 % (2026-12-25). Either way a standard EXR
// (every reader knows "none").
inline constexpr const char *kExrCompressionAuto = "auto";
inline constexpr double kExrAutoMinSaving = 0.2;

struct ExrWriteOptions {
  bool writeGroups = true;       // false: beauty only (--lightgroups off)
  bool writeHalves = true;       // write halfA/halfB layers if the image has 2 halves
  bool halfFloatGroups = false;  // store group and half layers as half float
  bool halfFloatBeauty = false;  // store R, G, B as half float
  // An OpenEXR compression by name (exr_file.h: "none", "rle", "zips",
  // "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"; unknown names
  // are an error), or kExrCompressionAuto (the default).
  std::string compression = kExrCompressionAuto;
  std::string sceneHash;            // written as lsc:sceneHash when non-empty
  std::string integrator;           // lsc:integrator when non-empty ("path", ...)
  // lsc:settings when non-empty: the render options that change pixels and
  // are not recorded otherwise (lsc-pbrt: "quick=0"); parts must agree.
  std::string settings;
  // Samples per pixel of each half. Empty: halfA = ceil(spp/2),
  // halfB = floor(spp/2) (even/odd sample indices).
  std::vector<int64_t> halfSamples;
};

struct ExrReadOptions {
  bool readHalves = true;         // false: ignore halfA/halfB, read the full groups only
  bool replaceNonFinite = false;  // false: NaN/Inf in a layer is an error; true: set to 0 and count
};

// What a file said beyond the pixels.
struct LightGroupExrInfo {
  bool writtenByLsc = false;      // lsc:format present
  std::string sceneHash;
  std::vector<int64_t> halfSamples;  // per half read (empty if unknown)
  int64_t nonFiniteReplaced = 0;     // with replaceNonFinite
};

bool WriteLightGroupExr(const std::string &path, const LightGroupImage &image, std::string *error,
                        const ExrWriteOptions &options = {});

// The same file, written while it is being rendered (banded film,
// render.h): Open() writes the header, Append() adds completed rows in
// increasing y, Commit() finishes the file and renames it over `path`
// (AtomicFile: until then the output lives in a temporary beside it, which
// a failure or destruction without Commit() removes). WriteLightGroupExr is
// Open + Append(all rows) + Commit, so both write identical pixels (with
// automatic compression the first Append's rows choose the compression).
class LightGroupExrStream {
 public:
  LightGroupExrStream();
  ~LightGroupExrStream();
  LightGroupExrStream(const LightGroupExrStream &) = delete;
  LightGroupExrStream &operator=(const LightGroupExrStream &) = delete;

  // `shape` gives everything but the pixels and the height: width, groups,
  // halves, fullWidth/fullHeight, originX/originY, samplesPerPixel, seed.
  // The image written has `height` rows.
  bool Open(const std::string &path, const LightGroupImage &shape, int height, std::string *error,
            const ExrWriteOptions &options = {});
  // Writes rows [firstRow, firstRow + numRows) of `rows` (same width, groups
  // and halves as the shape) as the file's next rows. On failure the stream
  // is closed and its temporary removed.
  bool Append(const LightGroupImage &rows, int firstRow, int numRows, std::string *error);
  int NextRow() const;  // rows written so far
  bool Commit(std::string *error);  // fails unless all rows were written

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads what WriteLightGroupExr wrote (groups in order, halves, metadata), or
// any multi-layer EXR (scanline or tiled): then every layer with R, G and B
// channels is a group, in the order of the file's sorted channel names (as
// OpenImageIO lists them). Data window -> image, display window
// -> fullWidth/fullHeight/originX/originY.
//
// Accumulators: a file stores normalised values, so each half h gets
// sums = v * w_h, weights = w_h with w_h = that half's spp; when all halves
// have equal (or unknown) spp, w_h = 1, which keeps values bit-exact.
// With halves present the full groups are reconstructed from them
// (GroupRGB(g, -1) = spp-weighted mean of the halves); readHalves = false
// reads the file's full-group layers instead.
bool ReadLightGroupExr(const std::string &path, LightGroupImage *out, std::string *error);
bool ReadLightGroupExr(const std::string &path, LightGroupImage *out, std::string *error,
                       const ExrReadOptions &options, LightGroupExrInfo *info);

// Merges independent renders of one scene into `output` (rule above).
// All inputs must have the same channels, windows, groups and, when they
// have one, the same lsc:sceneHash. Streams row chunks of all inputs at once.
// Output metadata: lsc:spp and lsc:halfSpp are the sums; lsc:seed lists the
// inputs' seeds ("a+b+..."). Pixel types follow the first input.
bool MergeLightGroupExrs(const std::vector<std::string> &inputs, const std::string &output, std::string *error,
                         const std::string &compression = kExrCompressionAuto);

// Parts of one render (lsc-pbrt --sample-range) merged into the file the
// whole render writes. A part's file (lsc:sampleRanges present) holds, per
// half X = A, B: sumX.<group>.R/G/B (unnormalised filter-weighted sums),
// weightX (filter-weight sums), and for light-tracing integrators that
// splat (bdpt) splatX.<group>.R/G/B, plus a preview beauty R, G, B (the part
// as a render of its own units). Metadata: lsc:sampleRanges ("0:4"),
// lsc:rangeUnit ("samples", "chains", "iterations"), lsc:rangeTotal, and
// lsc:splatScale; lsc:spp, lsc:halfSpp and lsc:seed are the whole render's.
//
// Checks: every input is a part; all have the same lsc:sceneHash,
// integrator, settings, seed, sample counts, groups, windows and channels
// (an error names the file and the attribute); ranges do not overlap; they
// cover 0:total unless options.allowIncomplete, which writes the union as a
// part again (merge trees, previews). The error for a gap lists the missing
// ranges. The output has the group and half layers (a render with
// --halves on), or only the beauty when the parts' lsc:settings say
// "lightgroups=off".
//
// Exactness: parts are read in range order and each accumulator is summed
// over the parts in double and rounded once to float, then normalised as
// WriteLightGroupExr does. A single render sums the same float terms in
// float in another order (pixel by pixel within a tile, tile by tile), so
// pixels agree to float rounding, not bit for bit, except where each
// accumulator of the merge gets at most one non-zero part (e.g. two parts
// split at the halves' boundary: each half's sums are one part's). Bound,
// for non-negative terms (radiance with a non-negative filter): a relative
// difference of at most about 2 n 2^-24 per sum and per weight, n the
// number of terms (samples times filter footprint).
struct PartialMergeOptions {
  bool allowIncomplete = false;
  std::string compression = kExrCompressionAuto;
};
struct PartialMergeReport {
  RenderPart part;                   // unit, total and the ranges covered
  std::vector<SampleRange> missing;  // empty when complete
  bool complete = false;
};
bool MergePartialExrs(const std::vector<std::string> &inputs, const std::string &output,
                      const PartialMergeOptions &options, PartialMergeReport *report, std::string *error);

}  // namespace lsc
