// Reconstruction filters: pbrt-v3 defaults, shapes and integrals against
// closed forms.
#include <doctest/doctest.h>

#include <cmath>
#include <string>

#include "filter/filter.h"

using namespace lsc;

namespace {

Param FloatParam(const std::string &name, double v) {
  Param p;
  p.type = ParamType::Float;
  p.typeName = "float";
  p.name = name;
  p.numbers = {v};
  return p;
}

std::unique_ptr<Filter> Make(const std::string &name, const ParamSet &ps = ParamSet()) {
  const FilterFactory *f = FilterRegistry::Instance().Find(name);
  REQUIRE_MESSAGE(f != nullptr, "filter " << name << " not registered");
  std::vector<FilterProblem> problems;
  auto filter = (*f)(ps, &problems);
  REQUIRE(filter != nullptr);
  return filter;
}

// Midpoint rule over the filter's support.
double Integrate(const Filter &f, int n = 400) {
  double sum = 0, dx = 2.0 * f.radius.x / n, dy = 2.0 * f.radius.y / n;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      float x = float(-f.radius.x + (i + 0.5) * dx), y = float(-f.radius.y + (j + 0.5) * dy);
      sum += f.Evaluate({x, y});
    }
  return sum * dx * dy;
}

}  // namespace

TEST_CASE("filter: pbrt-v3 default radii") {
  CHECK(Make("box")->radius.x == 0.5f);
  CHECK(Make("box")->radius.y == 0.5f);
  CHECK(Make("triangle")->radius.x == 2.f);
  CHECK(Make("gaussian")->radius.x == 2.f);
  CHECK(Make("mitchell")->radius.y == 2.f);
  CHECK(Make("sinc")->radius.x == 4.f);
  ParamSet ps;
  ps.Add(FloatParam("xwidth", 1.5));
  ps.Add(FloatParam("ywidth", 0.75));
  auto b = Make("box", ps);
  CHECK(b->radius.x == 1.5f);
  CHECK(b->radius.y == 0.75f);
  ParamSet bad;
  bad.Add(FloatParam("xwidth", -1));
  CHECK(Make("triangle", bad)->radius.x == 2.f);  // rejected, default kept
}

TEST_CASE("filter: box and triangle integrate to their closed forms") {
  auto box = Make("box");
  CHECK(box->Evaluate({0.3f, -0.4f}) == 1.f);
  CHECK(Integrate(*box) == doctest::Approx(1.0).epsilon(1e-4));
  ParamSet ps;
  ps.Add(FloatParam("xwidth", 1.5));
  ps.Add(FloatParam("ywidth", 1.0));
  auto tri = Make("triangle", ps);
  CHECK(tri->Evaluate({0, 0}) == doctest::Approx(1.5));
  CHECK(tri->Evaluate({1.5f, 0}) == 0.f);
  CHECK(tri->Evaluate({0.5f, 0.5f}) == doctest::Approx(1.0 * 0.5));
  // integral of (r - |x|) over [-r, r] is r^2.
  CHECK(Integrate(*tri) == doctest::Approx(1.5 * 1.5 * 1.0 * 1.0).epsilon(1e-4));
}

TEST_CASE("filter: gaussian is positive and integrates to the closed form") {
  ParamSet ps;
  ps.Add(FloatParam("alpha", 1.5));
  auto g = Make("gaussian", ps);
  const double a = 1.5, r = 2;
  CHECK(g->Evaluate({0, 0}) == doctest::Approx(std::pow(1 - std::exp(-a * r * r), 2)));
  CHECK(g->Evaluate({2.f, 0.f}) == doctest::Approx(0.0).epsilon(1e-6));
  for (float x = -2; x <= 2; x += 0.25f) CHECK(g->Evaluate({x, 0.3f}) >= 0.f);
  double oneD = std::sqrt(M_PI / a) * std::erf(std::sqrt(a) * r) - 2 * r * std::exp(-a * r * r);
  CHECK(Integrate(*g) == doctest::Approx(oneD * oneD).epsilon(1e-4));
}

TEST_CASE("filter: mitchell integrates to 1 for any B, C and has negative lobes") {
  for (auto bc : {std::pair{1.0 / 3, 1.0 / 3}, std::pair{1.0, 0.0}, std::pair{0.0, 0.5}}) {
    ParamSet ps;
    ps.Add(FloatParam("B", bc.first));
    ps.Add(FloatParam("C", bc.second));
    auto m = Make("mitchell", ps);
    CAPTURE(bc.first);
    CAPTURE(bc.second);
    // The cubic integrates to 1 over [-2, 2]; stretched to radius r: (r/2)^2.
    CHECK(Integrate(*m) == doctest::Approx(1.0).epsilon(2e-4));
    double c0 = (6 - 2 * bc.first) / 6;
    CHECK(m->Evaluate({0, 0}) == doctest::Approx(c0 * c0));
    CHECK(m->Evaluate({2.f, 0}) == doctest::Approx(0.0).epsilon(1e-6));
  }
  auto def = Make("mitchell");
  CHECK(def->Evaluate({1.5f, 0.f}) < 0.f);  // behaviour 15
  ParamSet wide;
  wide.Add(FloatParam("xwidth", 3));
  wide.Add(FloatParam("ywidth", 1));
  CHECK(Integrate(*Make("mitchell", wide)) == doctest::Approx(1.5 * 0.5).epsilon(2e-4));
}

TEST_CASE("filter: windowed sinc has its zeros, lobes and window") {
  auto s = Make("sinc");
  CHECK(s->Evaluate({0, 0}) == doctest::Approx(1.0));
  for (float z : {1.f, 2.f, 3.f}) CHECK(std::abs(s->Evaluate({z, 0})) < 1e-6f);
  // sinc(1.5) * sinc(0.5) = (-2 / (3 pi)) * (2 / pi)
  CHECK(s->Evaluate({1.5f, 0}) == doctest::Approx(-4.0 / (3 * M_PI * M_PI)).epsilon(1e-5));
  CHECK(s->Evaluate({4.5f, 0}) == 0.f);
  // Separable.
  CHECK(s->Evaluate({0.7f, 1.3f}) == doctest::Approx(s->Evaluate({0.7f, 0}) * s->Evaluate({0, 1.3f})));
  // The windowed sinc's integral is close to (not exactly) 1.
  CHECK(Integrate(*s) == doctest::Approx(1.0).epsilon(0.05));
}
