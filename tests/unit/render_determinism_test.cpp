// Same seed -> bit-identical buffers whatever the thread count, also with a
// wide filter whose footprint crosses tile borders; a different seed gives
// a different image.
#include <doctest/doctest.h>

#include <cstring>

#include "render_test_util.h"

using namespace lsc;
using lsc::test::SameBits;

static const char *kScene = R"(
LookAt 0 2 -5  0 0.5 0  0 1 0
Camera "perspective" "float fov" [45]
Sampler "random" "integer pixelsamples" [8]
PixelFilter "gaussian" "float xwidth" [2.5] "float ywidth" [2.5]
Film "image" "integer xresolution" [40] "integer yresolution" [36]
Integrator "path" "integer maxdepth" [4]
WorldBegin
LightSource "infinite" "rgb L" [0.3 0.3 0.3]
AttributeBegin
  AreaLightSource "diffuse" "rgb L" [4 4 4]
  Translate 0 3 0
  Shape "sphere" "float radius" [0.3]
AttributeEnd
Material "plastic" "rgb Kd" [0.5 0.2 0.2]
Shape "sphere" "float radius" [0.7]
Material "matte"
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-5 -0.7 -5  5 -0.7 -5  5 -0.7 5  -5 -0.7 5]
WorldEnd
)";

TEST_CASE("render: same seed gives bit-identical images with 1 and 2 threads") {
  auto desc = test::ParseScene(kScene);
  RenderOptions o;
  o.quiet = true;
  o.halves = true;
  o.seed = 7;
  o.nThreads = 1;
  LightGroupImage a = Render(*desc, o);
  o.nThreads = 2;
  LightGroupImage b = Render(*desc, o);
  CHECK(SameBits(a, b));
  o.seed = 8;
  LightGroupImage c = Render(*desc, o);
  CHECK_FALSE(SameBits(a, c));
}
