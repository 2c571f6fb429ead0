// "triangle": separable tent max(0, rx - |x|) * max(0, ry - |y|), as pbrt-v3
// (not normalised: the film divides by the sum of weights). Default radius 2.
#include <algorithm>
#include <cmath>

#include "filter/filter.h"

namespace lsc {
namespace {

class TriangleFilter final : public Filter {
 public:
  explicit TriangleFilter(Vec2f radius) : Filter(radius) {}
  float Evaluate(Vec2f p) const override {
    return std::max(0.f, radius.x - std::abs(p.x)) * std::max(0.f, radius.y - std::abs(p.y));
  }
};

std::unique_ptr<Filter> CreateTriangleFilter(const ParamSet &params, std::vector<FilterProblem> *problems) {
  Vec2f radius = FilterRadiusParam(params, "triangle", 2.f, problems);
  return std::make_unique<TriangleFilter>(radius);
}

}  // namespace

LSC_REGISTER_PLUGIN(FilterRegistry, "triangle", CreateTriangleFilter);

}  // namespace lsc
