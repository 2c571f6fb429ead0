// LightGroupFilm: pbrt-v3's ImageFilm ("image") with one accumulation buffer
// per light group (and optionally two half-sample sets).
//
// Each camera sample is splatted with the reconstruction filter (via a
// precomputed 16x16 table, as pbrt-v3) over the pixels within the filter
// radius, into a FilmTile owned by one worker. Tiles are merged into the
// LightGroupImage by MergeTile(), which is not thread-safe for overlapping
// tiles: the renderer merges tiles one at a time in tile order (render.cpp),
// which keeps the result bit-identical for any thread count.
//
// Light-tracing integrators (BDPT, later): contributions that land on
// arbitrary pixels should go through AddSplat(), which accumulates into a
// per-group splat buffer (locked, pbrt-v3 style); FinishSplats(splatScale)
// folds them into the sums at the end (sum += weight * splat * splatScale,
// so that sum/weight gains exactly splat * splatScale as in pbrt-v3).
#pragma once
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "film/group_radiance.h"
#include "film/light_group_image.h"
#include "filter/filter.h"
#include "sampler/sampler.h"

namespace lsc {

// The largest xresolution / yresolution (2^24): a float raster position
// has whole-pixel precision up to there.
constexpr int kMaxFilmResolution = 1 << 24;

struct FilmParams {
  int xResolution = 640, yResolution = 480;  // full frame
  float crop[4] = {0, 1, 0, 1};              // xmin, xmax, ymin, ymax in NDC
  std::string filename;
  float scale = 1;
  float maxSampleLuminance = INFINITY;
  float diagonal = 35;                       // mm; only for the realistic camera (unused)
};

// Which half-sample set a pixel sample feeds: the first half of a pixel's
// samples or the second. Not the index parity: with low-discrepancy samplers
// (halton, sobol, 02sequence, maxmindist) even and odd samples cover different
// parts of the pixel and of the sample space, so parity halves differ
// systematically at every edge and the half-vs-half noise floor comes out
// orders of magnitude too high. The first and the second half of a pixel's
// samples are each a well-distributed set for every sampler (for random and
// stratified, a random subset), so each half is an unbiased estimate on its own.
inline int SampleHalf(int64_t sampleIndex, int64_t samplesPerPixel, int halves) {
  return halves > 1 && 2 * sampleIndex >= samplesPerPixel ? 1 : 0;
}

class LightGroupFilm {
 public:
  static constexpr int FilterTableWidth = 16;

  // windowRows >= 0: allocate only that many rows (see SetWindowRows);
  // -1: the whole image.
  LightGroupFilm(const FilmParams &params, const Filter &filter, std::vector<LightGroup> groups, int halves,
                 int windowRows = -1);

  const FilmParams &Params() const { return params_; }
  const Bounds2i &CroppedPixelBounds() const { return cropped_; }
  // Pixels whose samples can reach the cropped image through the filter.
  Bounds2i SampleBounds() const;
  int NumGroups() const { return image_.NumGroups(); }
  int NumHalves() const { return image_.NumHalves(); }

  class Tile {
   public:
    // pFilm in full-frame raster coordinates.
    void AddSample(Vec2f pFilm, const GroupRadiance &L, int half);
    const Bounds2i &PixelBounds() const { return bounds_; }

   private:
    friend class LightGroupFilm;
    const LightGroupFilm *film_ = nullptr;
    Bounds2i bounds_;
    int nGroups_ = 0, halves_ = 1;
    std::vector<float> sums_;     // [half][group][pixel][3]
    std::vector<float> weights_;  // [half][pixel]
    std::vector<GroupRadiance::Entry> scratch_;
    static constexpr size_t kMaxVectorGroups = 8;  // AddSample's vector path: groups per sample
  };
  // A tile buffer for samples taken in sampleBounds (reused: pass the
  // previous tile to avoid reallocations).
  void InitTile(const Bounds2i &sampleBounds, Tile *tile) const;
  void MergeTile(const Tile &tile);

  void AddSplat(Vec2f pFilm, int group, const Spectrum &v);
  void FinishSplats(float splatScale);

  // Rolling window of rows (banded rendering, render.cpp): the image then
  // holds only rows [WindowY0(), WindowY0() + Image().Height()) of the
  // cropped image (row 0 = the crop's top row); MergeTile() adds into those.
  // By default the window is the whole image. Splats need the whole image.
  void SetWindowRows(int rows);  // reallocates the image with `rows` rows, at y0 = 0
  int WindowY0() const { return windowY0_; }
  // Moves the window down to start at row y (>= WindowY0()): rows above y
  // are dropped, the rows that enter at the bottom start at zero.
  void SlideWindow(int y);
  // The cropped image's rows [y0, y1) that tiles whose samples lie in
  // sample rows [sy0, sy1) reach through the filter (InitTile's bounds).
  void TileRows(int sy0, int sy1, int *y0, int *y1) const;

  LightGroupImage &Image() { return image_; }
  LightGroupImage TakeImage() { return std::move(image_); }

 private:
  FilmParams params_;
  Vec2f filterRadius_, invFilterRadius_;
  float filterTable_[FilterTableWidth * FilterTableWidth];
  Bounds2i cropped_;
  LightGroupImage image_;
  int windowY0_ = 0;
  std::mutex splatMutex_;
  std::vector<float> splats_;  // [group][pixel][3], allocated on first splat
};

}  // namespace lsc
