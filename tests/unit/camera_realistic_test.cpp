// The realistic camera (pbrt-v3 RealisticCamera) with a lens we design here:
// two equal biconvex singlets (R = +-40 mm, 5 mm of n = 1.5 glass) on either
// side of an aperture stop, a thin-lens-like symmetric (Gauss-style) lens
// of about 23 mm focal length. Checks: rays from one film point converge at
// the focus distance, a point source there images to a small spot (and a
// defocused one does not), bad lens tables give file:line errors,
// determinism, and the corpus' realistic-camera scenes render.
#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "camera/realistic.h"
#include "parser_test_util.h"
#include "render/render.h"
#include "scene/scene.h"
#include "scene/scene_builder.h"

using namespace lsc;
using lsc::parser_test::Contains;
using lsc::parser_test::TempDir;

namespace {

const char *kLens = R"(# our symmetric test lens: radius thickness eta aperture-diameter (mm)
  40   5  1.5  20
 -40   3  0    20
   0   3  0    12   # aperture stop
  40   5  1.5  20
 -40  30  0    20
)";

std::string CameraScene(float focus, float aperture, const std::string &extra = "", float diagonal = 4) {
  return "LookAt 0 0 0  0 0 1  0 1 0\n"
         "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float aperturediameter\" " +
         std::to_string(aperture) + " \"float focusdistance\" " + std::to_string(focus) + extra +
         "\nFilm \"image\" \"integer xresolution\" 32 \"integer yresolution\" 32 \"float diagonal\" " +
         std::to_string(diagonal) + "\n"
         "Sampler \"random\" \"integer pixelsamples\" 16\n"
         "WorldBegin\n";
}

// RMS distance from their centroid of the points where the rays through the
// centre of the film cross the plane z = zPlane (camera space == world
// space here); *hits counts the rays that got through the lens. `pupil`:
// the fraction of the exit-pupil bounds sampled, about their centre.
double SpotRadius(const Camera &cam, float zPlane, int *hits, float pupil = 1) {
  const int n = 24;
  std::vector<Vec3f> pts;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      CameraSample cs;
      cs.pFilm = Vec2f(16, 16);
      cs.pLens = Vec2f(0.5f + pupil * ((i + 0.5f) / n - 0.5f), 0.5f + pupil * ((j + 0.5f) / n - 0.5f));
      cs.time = 0.5f;
      RayDifferential r;
      if (cam.GenerateRayDifferential(cs, &r) == 0) continue;
      if (r.d.z <= 0) continue;
      pts.push_back(r((zPlane - r.o.z) / r.d.z));
    }
  *hits = int(pts.size());
  Vec3f c;
  for (auto &p : pts) c += p;
  c = c / float(std::max<size_t>(1, pts.size()));
  double s = 0;
  for (auto &p : pts) s += DistanceSquared(p, c);
  return std::sqrt(s / double(std::max<size_t>(1, pts.size())));
}

std::unique_ptr<Scene> Build(const SceneDescription &desc) {
  BuildOptions bo;
  bo.quiet = true;
  return BuildScene(desc, bo);
}

}  // namespace

TEST_CASE("realistic camera: rays from a film point converge at the focus distance") {
  TempDir dir("realistic_focus");
  dir.Write("lens.dat", kLens);
  // The thick-lens focus is paraxial: the sharpest plane of the central
  // fifth of the pupil must be the focus distance (1%: the scan's step is
  // 2%). The whole pupil's marginal rays focus a little closer (spherical
  // aberration), but the spot there is still far smaller than defocused.
  for (float focus : {0.5f, 1.f}) {
    auto desc = ParseString(CameraScene(focus, 1) + "WorldEnd\n", "t.pbrt", dir.path.string());
    auto scene = Build(*desc);
    REQUIRE(scene->camera);
    int hits = 0;
    double best = INFINITY, bestZ = 0;
    for (int k = -10; k <= 10; ++k) {
      float z = focus * std::pow(1.2f, k / 10.f);
      double r = SpotRadius(*scene->camera, z, &hits, 0.2f);
      REQUIRE(hits > 300);
      if (r < best) best = r, bestZ = z;
    }
    int h;
    double atFocus = SpotRadius(*scene->camera, focus, &h);
    double defocused = SpotRadius(*scene->camera, focus * 1.25f, &h);
    INFO("focus " << focus << ": sharpest at " << bestZ << " (rms " << best << " m); at the focus distance "
                  << atFocus << ", at 1.25x " << defocused);
    CHECK(std::abs(bestZ - focus) < 0.01 * focus);
    CHECK(atFocus < 0.1 * defocused);
  }
}

namespace {

// Render of a small emitting sphere (radius 1 mm, L = 10) on the axis at
// 0.3 m, the camera (4 mm stop, 2 mm film diagonal) focused at `focus`.
std::vector<float> RenderSpot(const std::string &dir, float focus, uint64_t seed) {
  std::string scene = CameraScene(focus, 4, "", 2) + R"(
AttributeBegin
AreaLightSource "diffuse" "rgb L" [10 10 10]
Translate 0 0 0.3
Shape "sphere" "float radius" 0.001
AttributeEnd
WorldEnd
)";
  auto desc = ParseString(scene, "t.pbrt", dir);
  RenderOptions ro;
  ro.quiet = true;
  ro.seed = seed;
  ro.sppOverride = 64;
  return Render(*desc, ro).Combine();
}

struct Spot {
  double peak = 0, centre = 0, rms = 0, total = 0;  // centre: mean of the 4 central pixels
};
// Peak, total and RMS radius (pixels, about the centroid) of the green channel.
Spot Measure(const std::vector<float> &rgb, int res) {
  Spot s;
  double cx = 0, cy = 0;
  for (int y = 0; y < res; ++y)
    for (int x = 0; x < res; ++x) {
      double v = rgb[size_t(3 * (y * res + x) + 1)];
      s.peak = std::max(s.peak, v);
      s.total += v;
      cx += v * (x + 0.5);
      cy += v * (y + 0.5);
    }
  cx /= s.total;
  cy /= s.total;
  for (int y = 0; y < res; ++y)
    for (int x = 0; x < res; ++x) {
      double v = rgb[size_t(3 * (y * res + x) + 1)];
      s.rms += v * ((x + 0.5 - cx) * (x + 0.5 - cx) + (y + 0.5 - cy) * (y + 0.5 - cy));
    }
  s.rms = std::sqrt(s.rms / s.total);
  for (int y = res / 2 - 1; y <= res / 2; ++y)
    for (int x = res / 2 - 1; x <= res / 2; ++x) s.centre += rgb[size_t(3 * (y * res + x) + 1)] / 4.0;
  return s;
}

}  // namespace

TEST_CASE("realistic camera: a point at the focus distance renders as a small sharp spot, same seed, same image") {
  TempDir dir("realistic_spot");
  dir.Write("lens.dat", kLens);
  std::vector<float> focused = RenderSpot(dir.path.string(), 0.3f, 1);
  std::vector<float> again = RenderSpot(dir.path.string(), 0.3f, 1);
  std::vector<float> defocused = RenderSpot(dir.path.string(), 3.f, 1);
  CHECK(focused == again);
  Spot f = Measure(focused, 32), d = Measure(defocused, 32);
  INFO("focused: peak " << f.peak << " rms " << f.rms << " px; focused at 3 m: peak " << d.peak << " rms " << d.rms);
  // Thin-lens figures (f = 23.1 mm, 44 um pixels): the sphere's image has a
  // radius of f r / z = 0.077 mm = 1.75 px (a uniform disk: rms 1.24 px);
  // in focus its central pixel is fully covered and shows L = 10 times the
  // share of exit-pupil-box samples that pass the round stop (pi/4: pbrt's
  // simple weighting scales by box areas, not by the pupil's) and cos^4 of
  // rays through a 4 mm pupil (> 0.98). Focused at 3 m the film is 1.75 mm
  // too close: a circle of confusion of radius ~3.2 px.
  // Each of the 4 central pixels averages 64 samples that are 0 or ~10
  // (binomial, sigma 0.5): their mean has sigma 0.26; 3.5 sigma bounds.
  const double expected = 10 * Pi / 4 * 0.99;
  INFO("centre mean " << f.centre << ", expected " << expected);
  CHECK(std::abs(f.centre - expected) < 0.9);
  CHECK(f.rms < 1.6);
  CHECK(d.rms > 1.6 * f.rms);
  CHECK(d.centre < 0.5 * f.centre);
  // The energy is the same: the spot only spreads.
  CHECK(d.total == doctest::Approx(f.total).epsilon(0.1));
}

TEST_CASE("realistic camera: bad lens tables are reported with file:line") {
  std::vector<LensElementInterface> el;
  std::string err;
  CHECK(!ParseLensTable("# r t eta d\n40 5 1.5 20\n-40 3 1 abc\n", "l.dat", &el, &err));
  CHECK(Contains(err, "l.dat:3: error: expected a number"));
  CHECK(Contains(err, "'abc'"));
  CHECK(!ParseLensTable("40 5 1.5 20\n-40 3 1\n", "l.dat", &el, &err));
  CHECK(Contains(err, "l.dat:2: error:"));
  CHECK(Contains(err, "multiple of four"));
  CHECK(!ParseLensTable("40 5 1.5 -20\n", "l.dat", &el, &err));
  CHECK(Contains(err, "l.dat:1: error: aperture diameter must be positive"));
  CHECK(!ParseLensTable("# nothing\n", "l.dat", &el, &err));
  CHECK(Contains(err, "empty"));
  CHECK(!ParseLensTable("40 5 1.5 1e999\n", "l.dat", &el, &err));
  REQUIRE(ParseLensTable(kLens, "l.dat", &el, &err));
  REQUIRE(el.size() == 5);
  CHECK(el[2].curvatureRadius == 0);
  CHECK(el[0].apertureRadius == doctest::Approx(0.010f));  // mm diameter -> m radius
  CHECK(el[4].thickness == doctest::Approx(0.030f));

  // Through the scene: no camera, and the error names the scene statement.
  TempDir dir("realistic_bad");
  dir.Write("lens.dat", "40 5 1.5 20\n-40 3 1 x\n");
  for (const char *lens : {"lens.dat", "missing.dat"}) {
    std::string text = std::string("Camera \"realistic\" \"string lensfile\" \"") + lens + "\"\nWorldBegin\nWorldEnd\n";
    auto desc = ParseString(text, "t.pbrt", dir.path.string());
    auto scene = Build(*desc);
    CHECK(!scene->camera);
    std::string all;
    for (auto &d : scene->ctx->diagnostics) all += desc->Location(d.span) + ": " + d.message + "\n";
    INFO(all);
    CHECK(Contains(all, "t.pbrt:1:"));
    CHECK(Contains(all, std::string(lens) == "lens.dat" ? "lens.dat:2: error: expected a number" : "cannot read lens file"));
  }
  // A focus distance inside the lens' focal range cannot be focused.
  dir.Write("good.dat", kLens);
  auto desc = ParseString("Camera \"realistic\" \"string lensfile\" \"good.dat\" \"float focusdistance\" 0.05\n"
                          "WorldBegin\nWorldEnd\n", "t.pbrt", dir.path.string());
  auto scene = Build(*desc);
  CHECK(!scene->camera);
  REQUIRE(!scene->ctx->diagnostics.empty());
  CHECK(Contains(scene->ctx->diagnostics.back().message, "too short"));
}

TEST_CASE("realistic camera: corpus scenes with a realistic camera render") {
  namespace fs = std::filesystem;
  fs::path corpus = fs::path(LSC_SHARED_DIR) / "pbrt-v3-scenes";
  if (!fs::exists(corpus)) {
    MESSAGE("skipped: " << corpus.string() << " is absent");
    return;
  }
  int found = 0;
  for (auto &e : fs::recursive_directory_iterator(corpus, fs::directory_options::skip_permission_denied)) {
    if (!e.is_regular_file() || e.path().extension() != ".pbrt") continue;
    std::ifstream in(e.path());
    std::string text((std::istreambuf_iterator<char>(in)), {});
    if (!Contains(text, "\"realistic\"")) continue;
    ++found;
    auto desc = ParseFiles({e.path().string()});
    RenderOptions ro;
    ro.quiet = true;
    ro.sppOverride = 1;
    ro.haveCrop = true;
    ro.crop[0] = 0.45f, ro.crop[1] = 0.55f, ro.crop[2] = 0.45f, ro.crop[3] = 0.55f;
    LightGroupImage img = Render(*desc, ro);
    CHECK_MESSAGE(img.NumPixels() > 0, e.path().string());
  }
  if (found == 0) MESSAGE("no scene in " << corpus.string() << " uses the realistic camera (nothing to render)");
}
