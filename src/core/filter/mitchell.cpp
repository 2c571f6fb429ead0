// "mitchell": separable Mitchell-Netravali cubic with parameters B and C
// (default 1/3, 1/3), stretched so that its support [-2, 2] covers the radius
// (default 2). Has negative lobes (behaviour 15: pixels may go negative).
#include <cmath>

#include "filter/filter.h"

namespace lsc {
namespace {

class MitchellFilter final : public Filter {
 public:
  MitchellFilter(Vec2f radius, float B, float C)
      : Filter(radius), invRadius_(1.f / radius.x, 1.f / radius.y), B_(B), C_(C) {}
  float Evaluate(Vec2f p) const override {
    return Mitchell1D(p.x * invRadius_.x) * Mitchell1D(p.y * invRadius_.y);
  }

 private:
  // x in [-1, 1] (relative to the radius) maps to the cubic's [-2, 2].
  float Mitchell1D(float x) const {
    const float B = B_, C = C_;
    x = std::abs(2 * x);
    if (x > 2) return 0;
    if (x > 1)
      return ((-B - 6 * C) * x * x * x + (6 * B + 30 * C) * x * x + (-12 * B - 48 * C) * x +
              (8 * B + 24 * C)) * (1.f / 6.f);
    return ((12 - 9 * B - 6 * C) * x * x * x + (-18 + 12 * B + 6 * C) * x * x + (6 - 2 * B)) *
           (1.f / 6.f);
  }
  Vec2f invRadius_;
  float B_, C_;
};

std::unique_ptr<Filter> CreateMitchellFilter(const ParamSet &params, std::vector<FilterProblem> *problems) {
  Vec2f radius = FilterRadiusParam(params, "mitchell", 2.f, problems);
  float B = params.GetFloat("B", 1.f / 3.f), C = params.GetFloat("C", 1.f / 3.f);
  return std::make_unique<MitchellFilter>(radius, B, C);
}

}  // namespace

LSC_REGISTER_PLUGIN(FilterRegistry, "mitchell", CreateMitchellFilter);

}  // namespace lsc
