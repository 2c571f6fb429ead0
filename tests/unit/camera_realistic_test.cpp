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

std::string CameraScene(float focus, float aperture, const std::string &extra = "") {
  return "LookAt 0 0 0  0 0 1  0 1 0\n"
         "Camera \"realistic\" \"string lensfile\" \"lens.dat\" \"float aperturediameter\" " +
         std::to_string(aperture) + " \"float focusdistance\" " + std::to_string(focus) + extra +
         "\nFilm \"image\" \"integer xresolution\" 32 \"integer yresolution\" 32 \"float diagonal\" 4\n"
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
