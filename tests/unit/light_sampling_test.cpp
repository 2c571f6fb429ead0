// The spatial light-sampling strategy's variance with infinite lights
// (integrator.cpp, NeeShare): path and volpath pair an infinite light's
// next-event estimation with the continuation ray, so the sky's BSDF-sampled
// part arrives whichever light is chosen, and a choice of the sky is worth
// only its light-sampled part. pbrt-v3's voxel terms (the sky's whole
// Li / pdf) gave a uniform sky 74 % of the choices on a floor under a sun,
// and 12.9x power's per-pixel variance at equal spp (pbrt-v3 itself: 7.4x).
//
// A matte floor seen from above under a distant light and an infinite light:
// every pixel has the same expectation (the floor is unoccluded), so the
// spread of the pixel values is the per-pixel variance. 64x64 pixels, 16 spp;
// over 6 seeds each variance's spread was within +-3 % (bench/README.md,
// "Session 10: the spatial strategy under a sun + sky").
#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <fstream>

#include "file_test_util.h"
#include "render_test_util.h"

using namespace lsc;

namespace {

struct PixelStats {
  double mean = 0, var = 0;
  int n = 0;
};

// Luminance-like mean of R, G, B over all pixels: their mean and variance.
PixelStats Stats(const LightGroupImage &img) {
  std::vector<float> rgb = img.Combine();
  PixelStats s;
  s.n = int(rgb.size() / 3);
  double sum = 0, sum2 = 0;
  for (int i = 0; i < s.n; ++i) {
    const double v = (double(rgb[3 * size_t(i)]) + rgb[3 * size_t(i) + 1] + rgb[3 * size_t(i) + 2]) / 3;
    sum += v;
    sum2 += v * v;
  }
  s.mean = sum / s.n;
  s.var = std::max(0.0, sum2 / s.n - s.mean * s.mean);
  return s;
}

std::string FloorScene(const std::string &integrator, const std::string &strategy, const std::string &lights) {
  // Appended, not "literal" + std::string (GCC 12's false -Wrestrict).
  std::string s = R"(LookAt 0 5 0  0 0 0  0 0 1
Camera "perspective" "float fov" [30]
Film "image" "integer xresolution" [64] "integer yresolution" [64]
Sampler "random" "integer pixelsamples" [16]
Integrator ")";
  s += integrator;
  s += R"(" "integer maxdepth" [5] "string lightsamplestrategy" [")";
  s += strategy;
  s += "\"]\nWorldBegin\n";
  s += lights;
  s += R"(
Material "matte" "rgb Kd" [0.5 0.5 0.5]
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-50 0 -50  50 0 -50  50 0 50  -50 0 50]
WorldEnd
)";
  return s;
}

PixelStats RenderPixelStats(const std::string &text, uint64_t seed) {
  RenderOptions opts;
  opts.seed = seed;
  return Stats(test::RenderText(text, opts));
}

// The two renders' means differ by less than 4 standard errors (each from
// its independent pixels' spread).
void CheckSameMean(const PixelStats &a, const PixelStats &b) {
  const double se = std::sqrt(a.var / a.n + b.var / b.n);
  INFO("means " << a.mean << " " << b.mean << " se " << se);
  CHECK(std::abs(a.mean - b.mean) < 4 * se);
}

}  // namespace

TEST_CASE("light sampling: spatial under a distant light and a uniform sky: variance at most 2.5x power's") {
  // Measured (6 seeds): spatial 0.00235, power 0.00116 (2.0x); with
  // pbrt-v3's voxel terms 0.0149 (12.9x), volpath's unpaired estimate 0.0086.
  const std::string lights = R"(LightSource "distant" "point from" [1 3 0.5] "point to" [0 0 0] "rgb L" [2 2 2]
LightSource "infinite" "rgb L" [0.4 0.45 0.5])";
  for (const char *integrator : {"path", "volpath"}) {
    PixelStats spatial = RenderPixelStats(FloorScene(integrator, "spatial", lights), 11);
    PixelStats power = RenderPixelStats(FloorScene(integrator, "power", lights), 12);
    MESSAGE(std::string(integrator) << ": variance spatial " << spatial.var << " power " << power.var << " ratio "
                                    << spatial.var / power.var);
    CHECK(spatial.var < 2.5 * power.var);
    CheckSameMean(spatial, power);
  }
}

TEST_CASE(
    "light sampling: spatial keeps next-event estimation for an environment map's sun: variance under 0.7x uniform's") {
  // A 128x64 lat-long map: a sky of 0.15-0.6 and a disk of 4.5 degrees at
  // 300 (11 texels, most of the floor's light), plus a distant light of 1.
  // The map's sampling density is high on the sun, so NeeShare keeps its
  // terms there and the map keeps most of the choices. Measured (6 seeds):
  // spatial 0.0164 (pbrt-v3's terms 0.0185), uniform 0.0383, power 0.0570;
  // a constant factor of 0.1 on the map's terms (what fixes the uniform
  // sky above as well) would give it about uniform's share.
  test::ScopedTempDir dir("lsc_light_sampling");
  const std::string map = dir / "sun.pfm";
  {
    const int w = 128, h = 64;
    const double pi = 3.14159265358979323846;
    const double st = 50 * pi / 180, sp = 60 * pi / 180;
    const double sx = std::sin(st) * std::cos(sp), sy = std::sin(st) * std::sin(sp), sz = std::cos(st);
    std::vector<float> texels(size_t(w) * h * 3);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        const double theta = (y + 0.5) / h * pi, phi = (x + 0.5) / w * 2 * pi;
        const double dx = std::sin(theta) * std::cos(phi), dy = std::sin(theta) * std::sin(phi), dz = std::cos(theta);
        const double up = std::max(0.0, dz);
        float rgb[3] = {float(0.15 + 0.15 * up), float(0.2 + 0.2 * up), float(0.3 + 0.3 * up)};
        if (dx * sx + dy * sy + dz * sz > std::cos(4.5 * pi / 180)) {
          rgb[0] = 300.f;
          rgb[1] = 285.f;
          rgb[2] = 255.f;
        }
        // PFM rows run bottom to top.
        float *t = &texels[(size_t(h - 1 - y) * w + size_t(x)) * 3];
        for (int c = 0; c < 3; ++c) t[c] = rgb[c];
      }
    std::ofstream f(map, std::ios::binary);
    f << "PF\n" << w << " " << h << "\n-1.0\n";
    f.write(reinterpret_cast<const char *>(texels.data()), std::streamsize(texels.size() * sizeof(float)));
  }
  // Rotate: the map's +z (its top row) to the world's +y.
  std::string lights = R"(LightSource "distant" "point from" [-1 3 0.5] "point to" [0 0 0] "rgb L" [1 1 1]
AttributeBegin
Rotate -90 1 0 0
LightSource "infinite" "string mapname" [")";
  lights += map;
  lights += "\"]\nAttributeEnd";
  PixelStats spatial = RenderPixelStats(FloorScene("path", "spatial", lights), 21);
  PixelStats uniform = RenderPixelStats(FloorScene("path", "uniform", lights), 22);
  MESSAGE("variance spatial " << spatial.var << " uniform " << uniform.var << " ratio " << spatial.var / uniform.var);
  CHECK(spatial.var < 0.7 * uniform.var);
  CheckSameMean(spatial, uniform);
}
