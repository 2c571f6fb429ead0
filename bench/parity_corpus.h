// Parity with the real pbrt-v3 on every renderable scene of
// ../shared/pbrt-v3-scenes, the ../shared/refs scenes and our own parity
// scenes (tests/parity_scenes): the rows, the reduced scene variants both
// renderers get, the cache of pbrt-v3's renders, and the statistics.
// Used by bench_parity (renders pbrt-v3 into the cache, prints the table)
// and by tests/unit/parity_corpus_test.cpp (checks every row whose pbrt-v3
// renders are in the cache, skips the others with a message).
//
// Equal settings. A row names a scene file and reduced settings; only the
// Sampler, the Film resolution / crop window and, for mlt and sppm, the
// Integrator's sample count (mutationsperpixel / iterations, plus the row's
// own extra parameters) are changed, as refs/tools/render_refs.py does.
// The variant's text is written next to symlinks to every entry of the
// scene's folder (relative file names resolve as in the original), outside
// the repository, and both renderers read the same text:
//   A    the low render: Sampler "random" (or the scene's own, ownSampler)
//        at `spp`; mlt: mutationsperpixel = spp; sppm: iterations = spp.
//        lsc renders exactly this text (with a seed).
//   B    pbrt-v3 again, independent of A, where pbrt-v3 allows it: random
//        with spp + 1 samples (its random sampler draws from one stream per
//        tile, so one sample more per pixel shifts every pixel's numbers
//        but the tile's first), mlt with 90 % of the bootstrap samples
//        (other chain start states). Deterministic samplers and sppm have
//        no independent second render (B absent).
//   R    the long reference: 02sequence at spp * refFactor, same window (or
//        the full frame, cut to the window, with refFullFrame). For mlt and
//        sppm R is a BDPT render (same maxdepth) at spp * refFactor samples
//        per pixel: pbrt-v3's mlt and sppm have no seed, so a longer render
//        of theirs repeats the short one (the same bootstrap samples, chain
//        start states and first mutations; the same Halton camera samples
//        and photons) and A measured against it looks far less noisy than it
//        is: int-sppm's 64-iteration render has relMSE 0.0114 against
//        pbrt-v3's own 1024-iteration render but 0.0124 against BDPT, as
//        lsc's (0.0129 and 0.0124). sppm is consistent but biased (the
//        kernel blur), so its means are compared with A's, not R's.
// pbrt-v3 writes PFM (float32; a crop window's pixels only).
//
// The statistics (tests/README.md, "Parity with pbrt-v3"): per channel
// image means with a standard error from block sums; relMSE against R per
// pixel and of 8x8-pixel block means; each compared with pbrt-v3's own
// value at the same settings and the spread of the statistic.
#pragma once
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "image/image_io.h"
#include "parser/parser.h"
#include "parser/span_edit.h"
#include "render/render.h"

namespace lsc::parity {

namespace fs = std::filesystem;

// Where a row's scene file lives.
enum class Root { Corpus, Refs, Repo };

struct Row {
  const char *id;
  Root root;
  const char *file;            // relative to the root
  int xres = 0, yres = 0;      // reduced resolution; 0 = the scene's
  int spp = 16;                // A's sample count (mlt: mutations per pixel, sppm: iterations)
  int refFactor = 16;          // R = spp * refFactor
  bool ownSampler = false;     // keep the scene's Sampler type (its pixelsamples -> spp, stratified as it is)
  float crop[4] = {-1, -1, -1, -1};  // >= 0: the row's crop window (replaces the scene's)
  bool refFullFrame = false;   // R without crop window, cut to the row's window
  const char *extraIntegrator = "";  // more Integrator parameters (replacing the scene's of the same name)
  // Not empty: lsc differs from pbrt-v3 here on purpose (README's list);
  // the reason, and the test that pins lsc's behaviour.
  const char *deliberate = "";
  const char *note = "";
  // Checked by the ctest run of parity_corpus_test (when cached): cheap rows
  // (lsc renders them in about a second) covering every integrator, the
  // crop rows and our own scenes; LSC_PARITY_ALL=1 (or bench_parity) checks
  // every row.
  bool quick = false;
};

// Every renderable corpus scene (MANIFEST.md), every refs scene, our own.
inline const std::vector<Row> &Rows() {
  static const std::vector<Row> rows = {
      // ---- ../shared/pbrt-v3-scenes
      {.id = "cornell-box", .root = Root::Corpus, .file = "benedikt/cornell-box/scene.pbrt", .xres = 96, .yres = 96, .quick = true},
      {.id = "cornell-box-crop", .root = Root::Corpus, .file = "benedikt/cornell-box/scene.pbrt", .xres = 512,
       .yres = 512, .crop = {.4f, .6f, .4f, .6f}, .note = "crop window, path"},
      {.id = "coffee", .root = Root::Corpus, .file = "benedikt/coffee/scene.pbrt", .xres = 80, .yres = 100},
      {.id = "glass", .root = Root::Corpus, .file = "pbrt-v3/caustic-glass/glass.pbrt", .xres = 70, .yres = 100, .quick = true},
      {.id = "glass-crop", .root = Root::Corpus, .file = "pbrt-v3/caustic-glass/glass.pbrt", .xres = 70, .yres = 100,
       .crop = {.3f, .7f, .5f, .8f}, .refFullFrame = true,
       .deliberate = "bdpt with a crop window: pbrt-v3 divides the light-tracing splats by the samples of the "
                     "whole frame although only the crop's pixels were sampled, so its crop is darker than the "
                     "same region of its own full render; lsc scales them by (frame pixels) / (sampled pixels) "
                     "and matches the full render (tests: 'bdpt: wide filter, crop window and orthographic "
                     "camera stay unbiased', 'bdpt: wide filter, crop window and orthographic camera stay unbiased')", .quick = true},
      {.id = "f16-9a", .root = Root::Corpus, .file = "pbrt-v3/caustic-glass/f16-9a.pbrt", .xres = 70, .yres = 100},
      {.id = "f16-9b", .root = Root::Corpus, .file = "pbrt-v3/caustic-glass/f16-9b.pbrt", .xres = 70, .yres = 100},
      {.id = "f16-9c", .root = Root::Corpus, .file = "pbrt-v3/caustic-glass/f16-9c.pbrt", .xres = 70, .yres = 100,
       .note = "= f16-9b at these settings (only numiterations differs)"},
      {.id = "f16-11a", .root = Root::Corpus, .file = "pbrt-v3/caustic-glass/f16-11a.pbrt", .xres = 140, .yres = 200,
       .extraIntegrator = "\"integer photonsperiteration\" [1000]", .note = "its own crop window"},
      {.id = "f16-11b", .root = Root::Corpus, .file = "pbrt-v3/caustic-glass/f16-11b.pbrt", .xres = 140, .yres = 200,
       .spp = 4, .extraIntegrator = "\"integer photonsperiteration\" [16000]", .note = "its own crop window"},
      {.id = "cloud", .root = Root::Corpus, .file = "pbrt-v3/cloud/cloud.pbrt", .xres = 60, .yres = 60,
       .note = "its own crop window", .quick = true},
      {.id = "f15-4a", .root = Root::Corpus, .file = "pbrt-v3/cloud/f15-4a.pbrt", .xres = 60, .yres = 60},
      {.id = "f15-4b", .root = Root::Corpus, .file = "pbrt-v3/cloud/f15-4b.pbrt", .xres = 60, .yres = 60},
      {.id = "f15-4c", .root = Root::Corpus, .file = "pbrt-v3/cloud/f15-4c.pbrt", .xres = 60, .yres = 60},
      {.id = "smoke", .root = Root::Corpus, .file = "pbrt-v3/cloud/smoke.pbrt", .xres = 60, .yres = 60},
      {.id = "buddha-fractal", .root = Root::Corpus, .file = "pbrt-v3/buddha-fractal/buddha-fractal.pbrt",
       .xres = 50, .yres = 80},
      {.id = "f10-1ac", .root = Root::Corpus, .file = "pbrt-v3/figures/f10-1ac.pbrt", .xres = 40, .yres = 40,
       .spp = 2, .note = "512 light samples per camera sample"},
      {.id = "f10-1b", .root = Root::Corpus, .file = "pbrt-v3/figures/f10-1b.pbrt", .xres = 600, .yres = 600,
       .note = "its own crop window"},
      {.id = "f11-15", .root = Root::Corpus, .file = "pbrt-v3/figures/f11-15.pbrt", .xres = 80, .yres = 60},
      {.id = "f3-18", .root = Root::Corpus, .file = "pbrt-v3/figures/f3-18.pbrt", .xres = 80, .yres = 60, .quick = true},
      // The sampler figures, each with its own sampler (their subject), at 32x32.
      {.id = "f7-19a", .root = Root::Corpus, .file = "pbrt-v3/figures/f7-19a.pbrt", .xres = 32, .yres = 32,
       .spp = 64, .ownSampler = true, .note = "halton"},
      {.id = "f7-19b", .root = Root::Corpus, .file = "pbrt-v3/figures/f7-19b.pbrt", .xres = 32, .yres = 32,
       .ownSampler = true, .note = "random"},
      {.id = "f7-19c", .root = Root::Corpus, .file = "pbrt-v3/figures/f7-19c.pbrt", .xres = 32, .yres = 32,
       .ownSampler = true, .note = "stratified 4x4"},
      {.id = "f7-30a", .root = Root::Corpus, .file = "pbrt-v3/figures/f7-30a.pbrt", .xres = 32, .yres = 32,
       .spp = 64, .ownSampler = true, .note = "= f7-19a"},
      {.id = "f7-30b", .root = Root::Corpus, .file = "pbrt-v3/figures/f7-30b.pbrt", .xres = 32, .yres = 32,
       .ownSampler = true, .note = "= f7-19c"},
      {.id = "f7-30c", .root = Root::Corpus, .file = "pbrt-v3/figures/f7-30c.pbrt", .xres = 32, .yres = 32,
       .ownSampler = true, .note = "02sequence"},
      {.id = "f7-34a", .root = Root::Corpus, .file = "pbrt-v3/figures/f7-34a.pbrt", .xres = 32, .yres = 32,
       .ownSampler = true, .note = "= f7-19c"},
      {.id = "f7-34b", .root = Root::Corpus, .file = "pbrt-v3/figures/f7-34b.pbrt", .xres = 32, .yres = 32,
       .ownSampler = true, .note = "halton"},
      {.id = "f7-34c", .root = Root::Corpus, .file = "pbrt-v3/figures/f7-34c.pbrt", .xres = 32, .yres = 32,
       .ownSampler = true, .note = "sobol"},
      {.id = "f8-22", .root = Root::Corpus, .file = "pbrt-v3/figures/f8-22.pbrt", .xres = 80, .yres = 50},
      // ---- ../shared/refs (their own resolution)
      {.id = "refs/orientation", .root = Root::Refs, .file = "orientation.pbrt"},
      {.id = "refs/textures", .root = Root::Refs, .file = "textures.pbrt"},
      {.id = "refs/materials", .root = Root::Refs, .file = "materials.pbrt"},
      {.id = "refs/materials-more", .root = Root::Refs, .file = "materials-more.pbrt"},
      {.id = "refs/lights-analytic", .root = Root::Refs, .file = "lights-analytic.pbrt"},
      {.id = "refs/lights-env", .root = Root::Refs, .file = "lights-env.pbrt"},
      {.id = "refs/lights-area", .root = Root::Refs, .file = "lights-area.pbrt"},
      {.id = "refs/shapes-quadrics", .root = Root::Refs, .file = "shapes-quadrics.pbrt"},
      {.id = "refs/shapes-meshes", .root = Root::Refs, .file = "shapes-meshes.pbrt"},
      {.id = "refs/shapes-curves", .root = Root::Refs, .file = "shapes-curves.pbrt"},
      {.id = "refs/camera-dof", .root = Root::Refs, .file = "camera-dof.pbrt"},
      {.id = "refs/camera-ortho", .root = Root::Refs, .file = "camera-ortho.pbrt"},
      {.id = "refs/camera-env", .root = Root::Refs, .file = "camera-env.pbrt"},
      {.id = "refs/int-directlighting-all", .root = Root::Refs, .file = "int-directlighting-all.pbrt"},
      {.id = "refs/int-directlighting-one", .root = Root::Refs, .file = "int-directlighting-one.pbrt"},
      {.id = "refs/int-whitted", .root = Root::Refs, .file = "int-whitted.pbrt"},
      {.id = "refs/int-ao", .root = Root::Refs, .file = "int-ao.pbrt"},
      {.id = "refs/int-volpath-homog", .root = Root::Refs, .file = "int-volpath-homog.pbrt"},
      {.id = "refs/int-volpath-grid", .root = Root::Refs, .file = "int-volpath-grid.pbrt"},
      {.id = "refs/int-bdpt", .root = Root::Refs, .file = "int-bdpt.pbrt", .quick = true},
      {.id = "refs/int-mlt", .root = Root::Refs, .file = "int-mlt.pbrt", .spp = 64, .refFactor = 16, .quick = true},
      {.id = "refs/int-sppm", .root = Root::Refs, .file = "int-sppm.pbrt", .spp = 64, .refFactor = 16, .quick = true},
      {.id = "refs/int-mlt-crop", .root = Root::Refs, .file = "int-mlt.pbrt", .spp = 64, .refFactor = 16,
       .crop = {.2f, .7f, .3f, .8f}, .refFullFrame = true,
       .deliberate = "mlt with a crop window: as bdpt, pbrt-v3's light-tracing strategies (t = 1) are normalised "
                     "to the whole frame while the chains only sample the crop, so its crop is darker; lsc scales "
                     "them by (frame pixels) / (sampled pixels) (test: 'mlt: a crop window gives the full frame's "
                     "image of that region (unlike pbrt-v3)')", .quick = true},
      {.id = "refs/int-sppm-crop", .root = Root::Refs, .file = "int-sppm.pbrt", .spp = 64, .refFactor = 16,
       .crop = {.2f, .7f, .3f, .8f}, .refFullFrame = true, .quick = true},
      {.id = "refs/cornell-box", .root = Root::Refs, .file = "cornell-box/scene.pbrt"},
      {.id = "refs/caustic-glass", .root = Root::Refs, .file = "caustic-glass/glass.pbrt"},
      {.id = "refs/coffee", .root = Root::Refs, .file = "coffee/scene.pbrt"},
      // ---- our own (tests/parity_scenes)
      {.id = "lens-simple", .root = Root::Repo, .file = "lens-simple.pbrt", .note = "realistic camera", .quick = true},
      {.id = "lens-radiometric", .root = Root::Repo, .file = "lens-radiometric.pbrt",
       .note = "realistic camera, simpleweighting false", .quick = true},
      {.id = "disney", .root = Root::Repo, .file = "disney.pbrt", .note = "one Disney lobe per sphere", .quick = true},
  };
  return rows;
}

inline fs::path RepoDir() {
#ifdef LSC_SOURCE_DIR
  return LSC_SOURCE_DIR;
#else
  return fs::absolute(fs::path(__FILE__)).parent_path().parent_path();
#endif
}

inline fs::path SharedDir() {
  if (const char *e = std::getenv("LSC_SHARED_DIR"); e && *e) return e;
#ifdef LSC_SHARED_DIR
  return LSC_SHARED_DIR;
#else
  return RepoDir().parent_path() / "shared";
#endif
}

inline fs::path RootDir(Root r) {
  switch (r) {
    case Root::Corpus: return SharedDir() / "pbrt-v3-scenes";
    case Root::Refs: return SharedDir() / "refs" / "scenes";
    default: return RepoDir() / "tests" / "parity_scenes";
  }
}
inline fs::path ScenePath(const Row &row) { return RootDir(row.root) / row.file; }

// $LSC_PARITY_CACHE, else ~/.cache/lsc-parity (shared by every checkout).
inline fs::path CacheDir() {
  if (const char *e = std::getenv("LSC_PARITY_CACHE"); e && *e) return e;
  const char *home = std::getenv("HOME");
  return fs::path(home && *home ? home : "/tmp") / ".cache" / "lsc-parity";
}

inline uint64_t Fnv1a(const std::string &s, uint64_t h = 1469598103934665603ull) {
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}
inline std::string Hex(uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", (unsigned long long)v);
  return b;
}

enum class Kind { A, B, R };
inline const char *KindName(Kind k) { return k == Kind::A ? "A" : k == Kind::B ? "B" : "R"; }

// One reduced scene: its text, where it resolves files, its key.
struct Variant {
  std::string text;             // the whole top-level file
  fs::path sourceDir;           // the original scene's folder (lsc's search directory)
  std::string integrator;       // the scene's integrator type ("path" when absent)
  int xres = 0, yres = 0;       // frame resolution of this variant
  float crop[4] = {0, 1, 0, 1}; // window of this variant
  int spp = 0;                  // its sample count
  std::string key;              // hash of text and folder: the cache file name
  bool meansAgainstA = false;   // biased estimator (sppm): means are compared with A's, not R's
};

namespace detail {

inline std::string Num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

// The parameters of a directive as written, minus those named in `drop`.
inline std::string KeptParams(const SceneDescription &d, const Entity &e, const std::vector<std::string> &drop) {
  std::string out;
  for (const Param &p : e.params.Items()) {
    if (std::find(drop.begin(), drop.end(), p.name) != drop.end()) continue;
    out += " ";
    out += std::string(d.files.Text(p.span));
  }
  return out;
}

// Frame resolution pbrt-v3 uses for a Film entity (its defaults 1280x720).
inline void FilmResolution(const Entity &film, int *x, int *y) {
  *x = film.params.GetInt("xresolution", 1280);
  *y = film.params.GetInt("yresolution", 720);
}

}  // namespace detail

// Builds the variant of `row` of this kind; false with *error when the scene
// cannot be read or edited.
inline bool MakeVariant(const Row &row, Kind kind, Variant *v, std::string *error) {
  const fs::path path = ScenePath(row);
  std::unique_ptr<SceneDescription> d;
  try {
    d = ParseFiles({path.string()});
  } catch (const std::exception &e) {
    *error = e.what();
    return false;
  }
  v->sourceDir = path.parent_path();
  v->integrator = d->integrator.type.empty() ? "path" : d->integrator.type;
  const bool mlt = v->integrator == "mlt", sppm = v->integrator == "sppm";
  v->meansAgainstA = sppm;
  // mlt and sppm: R is BDPT (header comment), with the scene's maxdepth.
  const bool bdptRef = kind == Kind::R && (mlt || sppm);
  // The statement to insert new directives before: WorldBegin.
  int worldBegin = -1;
  for (size_t i = 0; i < d->directives.size(); ++i)
    if (d->directives[i].kind == DirectiveKind::WorldBegin) {
      worldBegin = int(i);
      break;
    }
  if (worldBegin < 0 || d->directives[size_t(worldBegin)].span.file != 0) {
    *error = path.string() + ": no WorldBegin in the top-level file";
    return false;
  }
  SpanEditor ed(d->files);
  std::string before;  // inserted before WorldBegin
  auto put = [&](const Entity &e, const std::string &text) -> bool {
    if (e.directive >= 0) {
      const Directive &dir = d->directives[size_t(e.directive)];
      if (dir.span.file != 0 || dir.crossesFiles) {
        *error = path.string() + ": the " + DirectiveName(dir.kind) + " statement is not in the top-level file";
        return false;
      }
      ed.Replace(dir.span, text);
    } else {
      before += text + "\n";
    }
    return true;
  };

  // Film: the row's resolution and window; no file name (--outfile names it).
  int fx = 0, fy = 0;
  detail::FilmResolution(d->film, &fx, &fy);
  if (row.xres > 0) fx = row.xres, fy = row.yres;
  v->xres = fx, v->yres = fy;
  std::vector<float> crop = d->film.params.GetFloats("cropwindow");
  bool haveCrop = crop.size() == 4;
  if (row.crop[0] >= 0) {
    crop.assign(row.crop, row.crop + 4);
    haveCrop = true;
  }
  if (kind == Kind::R && row.refFullFrame) haveCrop = false;
  std::string film = "Film \"" + (d->film.type.empty() ? std::string("image") : d->film.type) + "\"" +
                     detail::KeptParams(*d, d->film, {"xresolution", "yresolution", "cropwindow", "filename"}) +
                     " \"integer xresolution\" [" + std::to_string(fx) + "] \"integer yresolution\" [" +
                     std::to_string(fy) + "]";
  if (haveCrop) {
    film += " \"float cropwindow\" [";
    for (int i = 0; i < 4; ++i) film += (i ? " " : "") + detail::Num(crop[size_t(i)]);
    film += "]";
    for (int i = 0; i < 4; ++i) v->crop[i] = crop[size_t(i)];
  }
  if (!put(d->film, film)) return false;

  // Sampler (mlt and sppm ignore it: left as it is).
  int spp = row.spp;
  if (kind == Kind::R) spp *= row.refFactor;
  if (kind == Kind::B && !mlt && !sppm) spp += 1;
  v->spp = spp;
  if ((!mlt && !sppm) || bdptRef) {
    std::string sampler;
    if (kind == Kind::R) {
      sampler = "Sampler \"02sequence\" \"integer pixelsamples\" [" + std::to_string(spp) + "]";
    } else if (row.ownSampler) {
      std::string type = d->sampler.type.empty() ? "halton" : d->sampler.type;
      if (type == "stratified") {
        sampler = "Sampler \"stratified\"" + detail::KeptParams(*d, d->sampler, {});
        v->spp = d->sampler.params.GetInt("xsamples", 4) * d->sampler.params.GetInt("ysamples", 4);
      } else {
        sampler = "Sampler \"" + type + "\"" + detail::KeptParams(*d, d->sampler, {"pixelsamples"}) +
                  " \"integer pixelsamples\" [" + std::to_string(spp) + "]";
      }
    } else {
      sampler = "Sampler \"random\" \"integer pixelsamples\" [" + std::to_string(spp) + "]";
    }
    if (!put(d->sampler, sampler)) return false;
  }

  // Integrator: mlt's and sppm's sample counts, and the row's parameters.
  std::string extra = row.extraIntegrator;
  std::vector<std::string> drop;
  std::unique_ptr<SceneDescription> extraParsed =
      ParseString("Integrator \"x\" " + extra + "\nWorldBegin\nWorldEnd\n", "extra", "");
  for (const Param &p : extraParsed->integrator.params.Items()) drop.push_back(p.name);
  if (mlt) {
    extra += " \"integer mutationsperpixel\" [" + std::to_string(spp) + "]";
    drop.push_back("mutationsperpixel");
    if (kind == Kind::B) {
      int boot = d->integrator.params.GetInt("bootstrapsamples", 100000);
      extra += " \"integer bootstrapsamples\" [" + std::to_string(std::max(1, boot * 9 / 10)) + "]";
      drop.push_back("bootstrapsamples");
    }
  }
  if (sppm) {
    extra += " \"integer iterations\" [" + std::to_string(spp) + "]";
    drop.push_back("iterations");
    drop.push_back("numiterations");
  }
  if (bdptRef) {
    const int maxDepth = d->integrator.params.GetInt("maxdepth", 5);
    if (!put(d->integrator, "Integrator \"bdpt\" \"integer maxdepth\" [" + std::to_string(maxDepth) + "]"))
      return false;
  } else if (!extra.empty()) {
    std::string integ = "Integrator \"" + v->integrator + "\"" + detail::KeptParams(*d, d->integrator, drop) + " " + extra;
    if (!put(d->integrator, integ)) return false;
  }
  if (!before.empty()) ed.Insert(0, d->directives[size_t(worldBegin)].span.begin, before);

  std::map<int, std::string> out;
  if (!ed.Apply(&out, error)) return false;
  v->text = "# lsc parity variant " + std::string(KindName(kind)) + " of " + path.string() + " (row " + row.id +
            ")\n" + out[0];
  // Rows that end up with the same text (f7-19a and f7-30a, every R of the
  // f7 scenes) share their renders: the key ignores the comment line.
  v->key = Hex(Fnv1a(out[0], Fnv1a(v->sourceDir.string())));
  return true;
}

// The folder a variant's file is written to: symlinks to every entry of the
// scene's folder, so that relative names resolve as in the original.
inline fs::path MirrorDir(const fs::path &sourceDir) {
  return CacheDir() / "mirror" / Hex(Fnv1a(fs::absolute(sourceDir).lexically_normal().string()));
}

inline bool WriteVariantFile(const Variant &v, fs::path *file, std::string *error) {
  const fs::path dir = MirrorDir(v.sourceDir);
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) {
    *error = dir.string() + ": " + ec.message();
    return false;
  }
  for (const auto &e : fs::directory_iterator(v.sourceDir, ec)) {
    fs::path link = dir / e.path().filename();
    if (!fs::is_symlink(link) && !fs::exists(link)) fs::create_symlink(fs::absolute(e.path()), link, ec);
  }
  *file = dir / ("lsc-parity-" + v.key + ".pbrt");
  std::ofstream out(*file, std::ios::binary);
  out << v.text;
  if (!out) {
    *error = file->string() + ": cannot write";
    return false;
  }
  return true;
}

// Whether pbrt-v3 can make a render B independent of A (header comment).
inline bool HasB(const Row &row, const Variant &a) {
  if (a.integrator == "mlt") return true;
  if (a.integrator == "sppm") return false;
  if (!row.ownSampler) return true;
  std::unique_ptr<SceneDescription> d = ParseFiles({ScenePath(row).string()});
  return d->sampler.type == "random";
}

// pbrt-v3's render of a variant in the cache, and its wall time.
inline fs::path CachedImage(const Variant &v) { return CacheDir() / "pbrt-v3" / (v.key + ".pfm"); }
inline fs::path CachedInfo(const Variant &v) { return CacheDir() / "pbrt-v3" / (v.key + ".txt"); }

inline double CachedSeconds(const Variant &v) {
  std::ifstream in(CachedInfo(v));
  std::string word;
  while (in >> word)
    if (word == "wall_s") {
      double s = -1;
      in >> s;
      return s;
    }
  return -1;
}

// ---------------------------------------------------------------- statistics

// An RGB image (3 floats per pixel, row 0 = top).
struct Rgb {
  int w = 0, h = 0;
  std::vector<float> px;
  float At(int x, int y, int c) const { return px[(size_t(y) * size_t(w) + size_t(x)) * 3 + size_t(c)]; }
};

inline bool ReadRgb(const fs::path &p, Rgb *out, std::string *error) {
  Image img;
  if (!ReadImage(p.string(), &img, error, false)) return false;
  img = ToRGB(img);
  out->w = img.width, out->h = img.height;
  out->px = std::move(img.pixels);
  return true;
}

// The part of `full` (a frame of xres x yres) inside the crop window, with
// pbrt-v3's pixel bounds (ceil of resolution times the window).
inline Rgb Cut(const Rgb &full, int xres, int yres, const float crop[4]) {
  int x0 = int(std::ceil(xres * crop[0])), x1 = int(std::ceil(xres * crop[1]));
  int y0 = int(std::ceil(yres * crop[2])), y1 = int(std::ceil(yres * crop[3]));
  Rgb out;
  out.w = x1 - x0, out.h = y1 - y0;
  out.px.resize(size_t(out.w) * size_t(out.h) * 3);
  for (int y = 0; y < out.h; ++y)
    for (int x = 0; x < out.w; ++x)
      for (int c = 0; c < 3; ++c)
        out.px[(size_t(y) * size_t(out.w) + size_t(x)) * 3 + size_t(c)] = full.At(x + x0, y + y0, c);
  return out;
}

// lsc's render of a variant (the same text pbrt-v3 reads): the image and
// its two half-sample estimates; *seconds = the render's wall time.
inline bool RenderLsc(const Variant &v, uint64_t seed, int threads, Rgb *L, Rgb *L0, Rgb *L1, double *seconds,
                      std::string *error, double *scaleRelativeError = nullptr) {
  std::unique_ptr<SceneDescription> d;
  try {
    d = ParseString(v.text, "parity variant", v.sourceDir.string());
  } catch (const std::exception &e) {
    *error = e.what();
    return false;
  }
  RenderOptions ro;
  ro.nThreads = threads;
  ro.seed = seed;
  ro.quiet = true;
  ro.halves = true;
  RenderStats st;
  LightGroupImage img = Render(*d, ro, &st);
  if (img.NumPixels() == 0) {
    *error = "lsc rendered no image";
    return false;
  }
  *seconds = st.seconds;
  if (scaleRelativeError) *scaleRelativeError = st.imageScaleRelativeError;
  for (auto [out, half] : {std::pair{L, -1}, std::pair{L0, 0}, std::pair{L1, 1}}) {
    out->w = img.Width(), out->h = img.Height();
    out->px = img.Combine({}, half);
  }
  return true;
}

constexpr int kBlock = 8;         // block size of the block statistics (pixels)
constexpr double kEps = 1e-2;     // relMSE's denominator term (refs/README.md)

// Per channel means; a non-finite pixel value counts as 0 (and is counted).
inline void Means(const Rgb &a, double m[3], int *nonFinite = nullptr) {
  double s[3] = {0, 0, 0};
  int bad = 0;
  for (size_t i = 0; i < a.px.size(); ++i) {
    float v = a.px[i];
    if (!std::isfinite(v)) ++bad;
    else s[i % 3] += v;
  }
  double n = std::max<double>(1, double(a.w) * a.h);
  for (int c = 0; c < 3; ++c) m[c] = s[c] / n;
  if (nonFinite) *nonFinite = bad;
}

// Block means (kBlock x kBlock, partial blocks at the edges as they are).
inline Rgb BlockMeans(const Rgb &a) {
  Rgb out;
  out.w = (a.w + kBlock - 1) / kBlock, out.h = (a.h + kBlock - 1) / kBlock;
  out.px.assign(size_t(out.w) * size_t(out.h) * 3, 0.f);
  std::vector<double> s(out.px.size(), 0.0), n(size_t(out.w) * size_t(out.h), 0.0);
  for (int y = 0; y < a.h; ++y)
    for (int x = 0; x < a.w; ++x) {
      size_t b = size_t(y / kBlock) * size_t(out.w) + size_t(x / kBlock);
      n[b] += 1;
      for (int c = 0; c < 3; ++c) {
        float v = a.At(x, y, c);
        if (std::isfinite(v)) s[b * 3 + size_t(c)] += v;
      }
    }
  for (size_t i = 0; i < out.px.size(); ++i) out.px[i] = float(s[i] / std::max(1.0, n[i / 3]));
  return out;
}

// relMSE of x against r (refs/README.md) and its standard error from the
// spread of its block x block averages (independent blocks). Images of
// block means (whose pixels are already independent) pass block = 1: with
// kBlock there, a 32x32 image's 4x4 block means would form one block and
// the standard error would be 0.
struct RelMSE {
  double value = 0, se = 0;
};
inline RelMSE RelMSEOf(const Rgb &x, const Rgb &r, int block = kBlock) {
  RelMSE out;
  const int bw = (r.w + block - 1) / block, bh = (r.h + block - 1) / block;
  std::vector<double> bs(size_t(bw) * size_t(bh), 0.0), bn(bs.size(), 0.0);
  double sum = 0;
  for (int y = 0; y < r.h; ++y)
    for (int x0 = 0; x0 < r.w; ++x0) {
      double e = 0;
      for (int c = 0; c < 3; ++c) {
        double rv = r.At(x0, y, c), xv = x.At(x0, y, c);
        if (!std::isfinite(rv)) rv = 0;
        if (!std::isfinite(xv)) xv = 0;
        e += (xv - rv) * (xv - rv) / (rv * rv + kEps);
      }
      e /= 3;
      sum += e;
      size_t b = size_t(y / block) * size_t(bw) + size_t(x0 / block);
      bs[b] += e;
      bn[b] += 1;
    }
  const double n = double(r.w) * r.h;
  out.value = sum / n;
  // Standard error of the pixel mean from the blocks: var = sum over
  // blocks of (block sum - its pixels * mean)^2 / n^2.
  double v = 0;
  for (size_t b = 0; b < bs.size(); ++b) v += (bs[b] - bn[b] * out.value) * (bs[b] - bn[b] * out.value);
  out.se = std::sqrt(v) / n;
  return out;
}

// Standard error of the per channel means of an image from the difference
// D of two independent estimates of the same expectation, summed over
// blocks: var(mean of D) = sum_b D_b^2 / N^2. `scale` converts it to the
// estimate wanted (full image from two halves: 1/2; one of two renders:
// 1/sqrt 2).
inline void MeanSE(const Rgb &a, const Rgb &b, double scale, double se[3]) {
  Rgb ba = BlockMeans(a), bb = BlockMeans(b);
  const double n = double(a.w) * a.h;
  double v[3] = {0, 0, 0};
  for (int y = 0; y < ba.h; ++y)
    for (int x = 0; x < ba.w; ++x) {
      int pw = std::min(kBlock, a.w - x * kBlock), ph = std::min(kBlock, a.h - y * kBlock);
      for (int c = 0; c < 3; ++c) {
        double d = (double(ba.At(x, y, c)) - bb.At(x, y, c)) * pw * ph;
        v[c] += d * d;
      }
    }
  for (int c = 0; c < 3; ++c) se[c] = scale * std::sqrt(v[c]) / n;
}

// One row's comparison. L = lsc (with its two halves), A, B (optional) =
// pbrt-v3 at the same settings, R = pbrt-v3's long reference.
struct Result {
  double mL[3], mA[3], mR[3];   // means
  double seL[3], seR[3];        // standard errors of lsc's mean and of the one it is compared with
  double zMean[3];              // (mL - mR) / sqrt(seL^2 + seR^2); sppm: mA instead of mR
  double zMeanA[3];             // the same for pbrt-v3's A (its own consistency)
  RelMSE relL, relA, relB;      // per pixel
  RelMSE blkL, blkA, blkB;      // of block means
  bool haveB = false;
  double zRel = 0, zBlk = 0;    // lsc's excess over pbrt-v3's, in spreads
  int nonFinite = 0;
};

// Spread-normalised excess of lsc's statistic x over pbrt-v3's a (and b):
// the spread of one render's value is the largest of |a - b| / sqrt 2 and
// the block standard errors; the difference has that spread times
// sqrt(1 + 1 / renders averaged).
inline double Excess(const RelMSE &x, const RelMSE &a, const RelMSE *b) {
  double ref = b ? (a.value + b->value) / 2 : a.value;
  double s = std::max({x.se, a.se, b ? b->se : 0.0, b ? std::abs(a.value - b->value) / std::sqrt(2.0) : 0.0});
  double k = std::sqrt(1 + 1.0 / (b ? 2 : 1));
  return s > 0 ? (x.value - ref) / (s * k) : (x.value > ref ? INFINITY : 0);
}

// sppRatioAR: A's samples per pixel over R's (R's mean error from A's);
// scaleRelErr: the relative error of a factor lsc's whole image carries
// (MLT's normalisation, RenderStats::imageScaleRelativeError), which pbrt-v3's
// A shares in distribution; meansAgainstA: compare means with A, not R.
inline Result Compare(const Rgb &L, const Rgb &L0, const Rgb &L1, const Rgb &A, const Rgb *B, const Rgb &R,
                      double sppRatioAR, double scaleRelErr = 0, bool meansAgainstA = false) {
  Result r;
  Means(L, r.mL, &r.nonFinite);
  Means(A, r.mA);
  Means(R, r.mR);
  MeanSE(L0, L1, 0.5, r.seL);
  double seA[3];
  if (B) MeanSE(A, *B, 1 / std::sqrt(2.0), seA);
  else for (int c = 0; c < 3; ++c) seA[c] = r.seL[c];
  for (int c = 0; c < 3; ++c) {
    // lsc's standard error is at least pbrt-v3's at the same settings: one
    // render's half difference underestimates it where fireflies dominate
    // (int-bdpt at 16 spp: halves say 0.22 %, 8 seeds scatter by 0.6 %).
    if (B) r.seL[c] = std::max(r.seL[c], seA[c]);
    r.seL[c] = std::hypot(r.seL[c], r.mL[c] * scaleRelErr);
    seA[c] = std::hypot(seA[c], r.mA[c] * scaleRelErr);
    r.seR[c] = meansAgainstA ? seA[c] : seA[c] * std::sqrt(sppRatioAR);
    const double target = meansAgainstA ? r.mA[c] : r.mR[c];
    double s = std::sqrt(r.seL[c] * r.seL[c] + r.seR[c] * r.seR[c]);
    double sa = std::sqrt(seA[c] * seA[c] + r.seR[c] * r.seR[c]);
    r.zMean[c] = s > 0 ? (r.mL[c] - target) / s : 0;
    r.zMeanA[c] = sa > 0 ? (r.mA[c] - r.mR[c]) / sa : 0;
  }
  r.relL = RelMSEOf(L, R);
  r.relA = RelMSEOf(A, R);
  Rgb bR = BlockMeans(R);
  r.blkL = RelMSEOf(BlockMeans(L), bR, 1);
  r.blkA = RelMSEOf(BlockMeans(A), bR, 1);
  r.haveB = B != nullptr;
  if (B) {
    r.relB = RelMSEOf(*B, R);
    r.blkB = RelMSEOf(BlockMeans(*B), bR, 1);
  }
  r.zRel = Excess(r.relL, r.relA, B ? &r.relB : nullptr);
  r.zBlk = Excess(r.blkL, r.blkA, B ? &r.blkB : nullptr);
  return r;
}

// The bounds (tests/README.md): every channel mean within kMeanZ standard
// errors of R's, and lsc's relMSE (pixels and blocks) at most kRelZ spreads
// above pbrt-v3's.
constexpr double kMeanZ = 4, kRelZ = 4;
inline bool MeansOk(const Result &r) {
  for (int c = 0; c < 3; ++c)
    if (!(std::abs(r.zMean[c]) <= kMeanZ)) return false;
  return true;
}
inline bool RelOk(const Result &r) { return r.zRel <= kRelZ && r.zBlk <= kRelZ; }

}  // namespace lsc::parity
