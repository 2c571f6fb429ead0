// Caustic benchmark: a small spherical light shines through a glass sphere
// onto a diffuse floor (the focused caustic is reachable only by paths
// light -> glass -> glass -> floor -> camera). Path tracing can only find
// those by hitting the small light after a diffuse bounce; BDPT's light
// tracing (t = 1) samples them directly. Both integrators get the same wall
// time; the error of each is relMSE (refs/README.md formula) against a long
// BDPT reference, over the whole image and over the caustic region.
//
//   bench_caustic [--ref-spp N] [--bdpt-spp N] [--res N] [--threads N]
//
// Defaults: 64x64, reference 1024 spp, BDPT 16 spp (path gets BDPT's time).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "parser/parser.h"
#include "render/render.h"

using namespace lsc;

namespace {

std::string Scene(const std::string &integrator, int res, int spp) {
  return R"(
LookAt 0.6 3.0 -3.4   0.5 0.2 0   0 1 0
Camera "perspective" "float fov" [38]
Sampler "random" "integer pixelsamples" [)" +
         std::to_string(spp) + R"(]
Film "image" "integer xresolution" [)" +
         std::to_string(res) + R"(] "integer yresolution" [)" + std::to_string(res) + R"(]
)" + integrator + R"(
WorldBegin
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [120 110 90]
  Material "matte" "rgb Kd" [0 0 0]
  Translate -2.6 2.05 0
  Shape "sphere" "float radius" [0.08]
AttributeEnd
Material "matte" "rgb Kd" [0.6 0.6 0.6]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-4 0 -4  4 0 -4  4 0 4  -4 0 4]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-4 0 2  4 0 2  4 4 2  -4 4 2]
AttributeBegin
  Translate 0 0.55 0
  Material "glass" "float index" [1.5]
  Shape "sphere" "float radius" [0.5]
AttributeEnd
WorldEnd
)";
}

struct Result {
  std::vector<float> rgb;
  double seconds = 0;
};

Result RenderScene(const std::string &text, uint64_t seed, int threads) {
  auto desc = ParseString(text, "caustic.pbrt", ".");
  RenderOptions o;
  o.quiet = true;
  o.seed = seed;
  o.nThreads = threads;
  auto t0 = std::chrono::steady_clock::now();
  LightGroupImage img = Render(*desc, o);
  Result r;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.rgb = img.Combine();
  return r;
}

// relMSE over all pixels, and over the caustic: the pixels whose reference
// luminance is above 3x the image median (the focused light; the light
// source itself is not in view).
void RelMSE(const std::vector<float> &x, const std::vector<float> &ref, double *all, double *caustic) {
  size_t n = ref.size() / 3;
  std::vector<double> lum(n);
  for (size_t p = 0; p < n; ++p) lum[p] = (ref[3 * p] + ref[3 * p + 1] + ref[3 * p + 2]) / 3;
  std::vector<double> sorted = lum;
  std::nth_element(sorted.begin(), sorted.begin() + long(n / 2), sorted.end());
  double median = sorted[n / 2];
  double sa = 0, sc = 0;
  size_t nc = 0;
  for (size_t p = 0; p < n; ++p) {
    double e = 0;
    for (int c = 0; c < 3; ++c) {
      double r = ref[3 * p + size_t(c)], v = x[3 * p + size_t(c)];
      e += (v - r) * (v - r) / (r * r + 1e-2);
    }
    sa += e;
    if (lum[p] > 3 * median) {
      sc += e;
      ++nc;
    }
  }
  *all = sa / double(3 * n);
  *caustic = nc ? sc / double(3 * nc) : 0;
}

}  // namespace

int main(int argc, char **argv) {
  int refSpp = 1024, bdptSpp = 16, res = 64, threads = 0;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--ref-spp")) refSpp = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--bdpt-spp")) bdptSpp = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--res")) res = std::atoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--threads")) threads = std::atoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "usage: %s [--ref-spp N] [--bdpt-spp N] [--res N] [--threads N]\n", argv[0]);
      return 2;
    }
  }
  const std::string bdpt = R"(Integrator "bdpt" "integer maxdepth" [6])";
  const std::string path = R"(Integrator "path" "integer maxdepth" [6])";
  std::printf("caustic scene %dx%d, maxdepth 6; reference: bdpt %d spp ...\n", res, res, refSpp);
  std::fflush(stdout);
  Result ref = RenderScene(Scene(bdpt, res, refSpp), 1000, threads);
  std::printf("reference: %.1f s\n", ref.seconds);

  Result b = RenderScene(Scene(bdpt, res, bdptSpp), 1, threads);
  // Path tracing at equal time: measure its rate, then fill BDPT's time.
  Result probe = RenderScene(Scene(path, res, 16), 2, threads);
  int pathSpp = std::max(1, int(std::lround(16 * b.seconds / std::max(probe.seconds, 1e-3))));
  Result p = RenderScene(Scene(path, res, pathSpp), 3, threads);

  double bAll, bC, pAll, pC;
  RelMSE(b.rgb, ref.rgb, &bAll, &bC);
  RelMSE(p.rgb, ref.rgb, &pAll, &pC);
  std::printf("%-6s %6s %8s %14s %16s\n", "", "spp", "time [s]", "relMSE image", "relMSE caustic");
  std::printf("%-6s %6d %8.2f %14.5f %16.5f\n", "bdpt", bdptSpp, b.seconds, bAll, bC);
  std::printf("%-6s %6d %8.2f %14.5f %16.5f\n", "path", pathSpp, p.seconds, pAll, pC);
  std::printf("path / bdpt error at equal time: image %.1fx, caustic %.1fx\n", bAll > 0 ? pAll / bAll : 0,
              bC > 0 ? pC / bC : 0);
  return 0;
}
