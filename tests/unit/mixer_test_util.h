// The light mixer's tests: a small scene with every kind of light and of
// intensity statement the mixer edits, and the browser driver.
#pragma once
#include <filesystem>
#include <fstream>
#include <string>

namespace lsc::test {

// 160x120, six light groups: point "key", spot "spot" (blackbody I), area
// "fill", distant "sky" (with an rgb "scale"), point "rim" (with an xyz
// "scale") and a point "faint" that the LSC removes; matte geometry only,
// so that the noise-aware comparisons stay far below their bounds at 16
// samples per pixel.
inline std::string MixerTestScene(int spp = 16) {
  return R"(LookAt 0 2.2 -6  0 0.7 0  0 1 0
Camera "perspective" "float fov" [ 40 ]
Film "image" "integer xresolution" [ 160 ] "integer yresolution" [ 120 ]
Sampler "halton" "integer pixelsamples" [ )" +
         std::to_string(spp) + R"( ]
Integrator "path" "integer maxdepth" [ 3 ]
WorldBegin
AttributeBegin
  Material "matte" "rgb Kd" [ 0.6 0.6 0.6 ]
  Shape "trianglemesh" "integer indices" [ 0 1 2 0 2 3 ] "point P" [ -6 0 -6 6 0 -6 6 0 3 -6 0 3 ]
  Shape "trianglemesh" "integer indices" [ 0 1 2 0 2 3 ] "point P" [ -6 0 3 6 0 3 6 5 3 -6 5 3 ]
AttributeEnd
AttributeBegin
  Material "matte" "rgb Kd" [ 0.7 0.25 0.15 ]
  Translate -0.9 0.6 0
  Shape "sphere" "float radius" [ 0.6 ]
AttributeEnd
AttributeBegin
  Material "matte" "rgb Kd" [ 0.2 0.4 0.7 ]
  Translate 0.9 0.45 -0.3
  Shape "sphere" "float radius" [ 0.45 ]
AttributeEnd
LightSource "point" "string lightgroup" "key" "rgb I" [ 9 9 8.5 ] "point from" [ -2.5 3.5 -2 ]
LightSource "spot" "string lightgroup" "spot" "blackbody I" [ 5500 14 ] "point from" [ 2.5 3 -2.5 ]
    "point to" [ 0 0 0 ] "float coneangle" [ 35 ]
AttributeBegin
  AreaLightSource "diffuse" "string lightgroup" "fill" "rgb L" [ 2 2.2 2.6 ]
  Translate 3 1.5 -1
  Rotate -90 0 1 0
  Shape "trianglemesh" "integer indices" [ 0 1 2 0 2 3 ] "point P" [ -0.6 -0.6 0 0.6 -0.6 0 0.6 0.6 0 -0.6 0.6 0 ]
AttributeEnd
LightSource "distant" "string lightgroup" "sky" "point from" [ 0 4 -3 ] "point to" [ 0 0 0 ]
    "rgb L" [ 0.5 0.55 0.7 ] "rgb scale" [ 0.8 0.8 0.8 ]
LightSource "point" "string lightgroup" "rim" "rgb I" [ 3 3 3 ] "xyz scale" [ 0.9 1 1.1 ] "point from" [ 0 2.5 2 ]
LightSource "point" "string lightgroup" "faint" "rgb I" [ 0.03 0.03 0.03 ] "point from" [ 1 3 -2 ]
WorldEnd
)";
}

inline void WriteTextFile(const std::filesystem::path &p, const std::string &text) {
  std::ofstream(p, std::ios::binary) << text;
}

}  // namespace lsc::test
