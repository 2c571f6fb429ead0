// "box": constant weight over [-xwidth, xwidth] x [-ywidth, ywidth]
// (pbrt-v3: "xwidth"/"ywidth" are radii, default 0.5 = one pixel).
#include "filter/filter.h"

namespace lsc {
namespace {

class BoxFilter final : public Filter {
 public:
  explicit BoxFilter(Vec2f radius) : Filter(radius) {}
  float Evaluate(Vec2f) const override { return 1.f; }
};

std::unique_ptr<Filter> CreateBoxFilter(const ParamSet &params, std::vector<FilterProblem> *problems) {
  Vec2f radius = FilterRadiusParam(params, "box", 0.5f, problems);
  return std::make_unique<BoxFilter>(radius);
}

}  // namespace

LSC_REGISTER_PLUGIN(FilterRegistry, "box", CreateBoxFilter);

}  // namespace lsc
