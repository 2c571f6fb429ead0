// Animated transforms (math/animated_transform.h) and motion blur.
//
// Interpolation: rotations are slerped (angle linear in time, radius kept),
// scale and translation lerped; the decomposition reproduces the matrix.
// Motion blur: a black object in front of a constant white environment,
// seen by an orthographic camera, makes each pixel 1 - (fraction of the
// shutter time and pixel area it covers). The expected image is computed
// here from the geometry of the motion (4x4 sub-pixel points, 400 times);
// the render uses an 8x8 jittered stratified sampler (time is stratified
// too), whose per-pixel noise is ~0.02. A missing or wrong motion (start
// transform only, matrix lerp for rotations) changes whole regions by 0.2
// or more.
#include <doctest/doctest.h>

#include <cmath>
#include <functional>

#include "math/animated_transform.h"
#include "render_test_util.h"

using namespace lsc;

namespace {

bool NearMatrix(const Transform &a, const Transform &b, float eps) {
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (std::abs(a.Matrix().m[i][j] - b.Matrix().m[i][j]) > eps) return false;
  return true;
}

const int kRes = 48;
const float kHalf = 1.2f;  // screen window [-kHalf, kHalf]^2

const char *kHeader = R"(
Sampler "stratified" "integer xsamples" 8 "integer ysamples" 8 "bool jitter" "true"
PixelFilter "box"
Film "image" "integer xresolution" 48 "integer yresolution" 48
Integrator "path" "integer maxdepth" 1
)";
const char *kCamera = R"(LookAt 0 0 5  0 0 0  0 1 0
Camera "orthographic" "float screenwindow" [-1.2 1.2 -1.2 1.2]
)";
const char *kWorld = R"(WorldBegin
LightSource "infinite" "rgb L" [1 1 1]
Material "matte" "rgb Kd" [0 0 0]
)";
// The CTM of MovingDisk: x from -0.5 at shutter open to +0.5 at close.
const char *kMoveAlongX = R"(ActiveTransform StartTime
Translate -0.5 0 0
ActiveTransform EndTime
Translate 0.5 0 0
ActiveTransform All
)";

// covered(x, y, t): is world point (x, y) hidden at shutter fraction t.
// pbrt's LookAt from +z with up +y makes camera x = world -x, so raster x
// grows towards world -x; raster y grows towards world -y.
std::vector<double> Expected(const std::function<bool(double, double, double)> &covered) {
  std::vector<double> img(size_t(kRes * kRes));
  const int sub = 4, nt = 400;
  for (int py = 0; py < kRes; ++py)
    for (int px = 0; px < kRes; ++px) {
      int hits = 0;
      for (int sy = 0; sy < sub; ++sy)
        for (int sx = 0; sx < sub; ++sx) {
          double sxr = -kHalf + 2 * kHalf * (px + (sx + 0.5) / sub) / kRes;
          double syr = kHalf - 2 * kHalf * (py + (sy + 0.5) / sub) / kRes;
          double x = -sxr, y = syr;
          for (int it = 0; it < nt; ++it) hits += covered(x, y, (it + 0.5) / nt);
        }
      img[size_t(py * kRes + px)] = 1 - double(hits) / (sub * sub * nt);
    }
  return img;
}

void CompareImage(const std::string &scene, const std::vector<double> &expected) {
  LightGroupImage img = test::RenderText(scene);
  REQUIRE(img.Width() == kRes);
  std::vector<float> rgb = img.Combine();
  double sumErr = 0, maxErr = 0, blurred = 0;
  for (size_t i = 0; i < expected.size(); ++i) {
    double e = std::abs(double(rgb[3 * i + 1]) - expected[i]);
    sumErr += e;
    maxErr = std::max(maxErr, e);
    if (expected[i] > 0.05 && expected[i] < 0.95) ++blurred;
  }
  double meanErr = sumErr / double(expected.size());
  INFO("mean |error| " << meanErr << ", max " << maxErr << ", partly covered pixels " << blurred);
  REQUIRE(blurred > 50);  // the test means something only if there is blur
  CHECK(meanErr < 0.01);
  CHECK(maxErr < 0.15);
}

// A disk of radius r (the sphere's silhouette) centred at x = -0.5 + t.
bool MovingDisk(double x, double y, double t) {
  double cx = -0.5 + t, r = 0.3;
  return (x - cx) * (x - cx) + y * y < r * r;
}

}  // namespace

TEST_CASE("animated transform: rotation is slerped, scale and translation lerped") {
  // 0 -> 120 degrees about y, scale 1 -> 2, translation (0,0,0) -> (2,4,6).
  Transform end = Translate(Vec3f(2, 4, 6)) * RotateY(120) * Scale(2, 2, 2);
  AnimatedTransform a(Transform(), 0.f, end, 1.f);
  for (float t : {0.f, 0.25f, 0.5f, 0.8f, 1.f}) {
    Transform expected = Translate(Vec3f(2, 4, 6) * t) * RotateY(120 * t) * Scale(1 + t, 1 + t, 1 + t);
    INFO("t = " << t);
    CHECK(NearMatrix(a.Interpolate(t), expected, 2e-5f));
  }
  // Linear matrix interpolation would pass the point through radius
  // |lerp| < 1.5 at t = 0.5; slerp keeps it on the circle.
  Vec3f p = a.Interpolate(0.5f).ApplyPoint(Vec3f(1, 0, 0)) - Vec3f(1, 2, 3);
  CHECK(Length(p) == doctest::Approx(1.5f).epsilon(1e-5));
  // Clamped outside [startTime, endTime]; the times map linearly.
  AnimatedTransform b(Transform(), 2.f, RotateZ(90), 4.f);
  CHECK(b.Interpolate(1.f) == Transform());
  CHECK(b.Interpolate(5.f) == RotateZ(90));
  CHECK(NearMatrix(b.Interpolate(3.f), RotateZ(45), 1e-6f));
}

TEST_CASE("animated transform: shortest rotation and decomposition") {
  // 0 -> 270 degrees is the same end orientation as -90: pbrt-v3 goes the
  // short way (quaternions flipped to a positive dot product).
  AnimatedTransform a(Transform(), 0.f, RotateZ(270), 1.f);
  CHECK(NearMatrix(a.Interpolate(0.5f), RotateZ(-45), 1e-5f));
  // M = T R S with S symmetric (a non-uniform scale in a rotated frame).
  Transform S = RotateX(30) * Scale(1, 2, 3) * RotateX(-30);
  Transform M = Translate(Vec3f(1, -2, 3)) * Rotate(50, Vec3f(1, 1, 0)) * S;
  Vec3f T;
  Quaternion R;
  Matrix4 Sm;
  DecomposeTransform(M.Matrix(), &T, &R, &Sm);
  CHECK(NearMatrix(Translate(T) * R.ToTransform() * Transform(Sm), M, 1e-5f));
  CHECK(NearMatrix(R.ToTransform(), Rotate(50, Vec3f(1, 1, 0)), 1e-5f));
  CHECK(NearMatrix(Transform(Sm), S, 1e-5f));
  // A quaternion round trip.
  Transform rot = Rotate(163, Vec3f(-0.3f, 0.5f, 0.8f));
  CHECK(NearMatrix(Quaternion(rot).ToTransform(), rot, 1e-5f));
  // Slerp halfway between two rotations about z is the mean angle.
  Quaternion q = Slerp(0.5f, Quaternion(RotateZ(10)), Quaternion(RotateZ(70)));
  CHECK(NearMatrix(q.ToTransform(), RotateZ(40), 1e-5f));
}

TEST_CASE("animated transform: motion bounds hold the moving box") {
  Transform end = Translate(Vec3f(3, 0, 0)) * RotateZ(170) * Scale(1, 3, 1);
  AnimatedTransform a(Transform(), 0.f, end, 1.f);
  Bounds3f b;
  b.Expand(Vec3f(-1, -1, -1));
  b.Expand(Vec3f(2, 1, 1));
  Bounds3f mb = a.MotionBounds(b);
  for (int k = 0; k <= 100; ++k) {
    Transform x = a.Interpolate(k / 100.f);
    for (int c = 0; c < 8; ++c) {
      Vec3f p = x.ApplyPoint(Vec3f(c & 1 ? 2.f : -1.f, c & 2 ? 1.f : -1.f, c & 4 ? 1.f : -1.f));
      for (int i = 0; i < 3; ++i) {
        CHECK(p[i] >= mb.pMin[i] - 1e-4f);
        CHECK(p[i] <= mb.pMax[i] + 1e-4f);
      }
    }
  }
}

TEST_CASE("motion blur: a translating sphere covers each pixel for the analytic fraction of the shutter") {
  std::string scene = std::string(kHeader) + kCamera + kWorld + R"(
AttributeBegin
)" + kMoveAlongX + R"(Shape "sphere" "float radius" 0.3
AttributeEnd
WorldEnd
)";
  CompareImage(scene, Expected(MovingDisk));
}

TEST_CASE("motion blur: an animated ObjectInstance matches the analytic blur") {
  std::string scene = std::string(kHeader) + kCamera + kWorld + R"(
ObjectBegin "ball"
Shape "sphere" "float radius" 0.3
ObjectEnd
AttributeBegin
)" + kMoveAlongX + R"(ObjectInstance "ball"
AttributeEnd
WorldEnd
)";
  CompareImage(scene, Expected(MovingDisk));
}

TEST_CASE("motion blur: a moving camera blurs a still sphere") {
  // The camera goes from x = +0.5 to -0.5: relative to it the sphere moves
  // from -0.5 to +0.5, as in the test above.
  std::string scene = std::string(kHeader) + R"(
ActiveTransform StartTime
LookAt 0.5 0 5  0.5 0 0  0 1 0
ActiveTransform EndTime
LookAt -0.5 0 5  -0.5 0 0  0 1 0
ActiveTransform All
Camera "orthographic" "float screenwindow" [-1.2 1.2 -1.2 1.2]
)" + kWorld + R"(
Shape "sphere" "float radius" 0.3
WorldEnd
)";
  CompareImage(scene, Expected(MovingDisk));
}

TEST_CASE("motion blur: a rotating instanced bar sweeps a quarter disk (slerp, not matrix lerp)") {
  // A bar [0, 1] x [-0.05, 0.05] turning 0 -> 90 degrees about z over the
  // shutter. With matrix lerp its tip would pass at radius 0.71 at 45
  // degrees and the outer part of the quarter disk would stay white.
  std::string scene = std::string(kHeader) + kCamera + kWorld + R"(
ObjectBegin "bar"
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [0 -0.05 0  1 -0.05 0  1 0.05 0  0 0.05 0]
ObjectEnd
AttributeBegin
ActiveTransform EndTime
Rotate 90 0 0 1
ActiveTransform All
ObjectInstance "bar"
AttributeEnd
WorldEnd
)";
  auto bar = [](double x, double y, double t) {
    double th = t * Pi / 2, c = std::cos(th), s = std::sin(th);
    double u = c * x + s * y, v = -s * x + c * y;  // the point in the bar's frame
    return u >= 0 && u <= 1 && std::abs(v) <= 0.05;
  };
  CompareImage(scene, Expected(bar));
}

TEST_CASE("motion blur: an animated shape outside instances moves (pbrt-v3 TransformedPrimitive), and the same seed repeats") {
  std::string scene = std::string(kHeader) + kCamera + kWorld + R"(
AttributeBegin
ActiveTransform EndTime
Translate 1 0 0
ActiveTransform All
Translate -0.5 0 0
Shape "trianglemesh" "integer indices" [0 1 2 0 2 3] "point P" [-0.3 -0.3 0  0.3 -0.3 0  0.3 0.3 0  -0.3 0.3 0]
AttributeEnd
WorldEnd
)";
  auto square = [](double x, double y, double t) {
    double cx = -0.5 + t;
    return std::abs(x - cx) <= 0.3 && std::abs(y) <= 0.3;
  };
  CompareImage(scene, Expected(square));
  LightGroupImage a = test::RenderText(scene), b = test::RenderText(scene);
  CHECK(a.Combine() == b.Combine());
}
