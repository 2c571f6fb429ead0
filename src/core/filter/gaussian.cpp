// "gaussian": separable exp(-alpha x^2) shifted down by its value at the
// radius so that it reaches 0 there (pbrt-v3). Defaults: radius 2, alpha 2.
#include <algorithm>
#include <cmath>

#include "filter/filter.h"

namespace lsc {
namespace {

class GaussianFilter final : public Filter {
 public:
  GaussianFilter(Vec2f radius, float alpha)
      : Filter(radius), alpha_(alpha),
        expX_(std::exp(-alpha * radius.x * radius.x)),
        expY_(std::exp(-alpha * radius.y * radius.y)) {}
  float Evaluate(Vec2f p) const override { return Gaussian(p.x, expX_) * Gaussian(p.y, expY_); }

 private:
  float Gaussian(float d, float expv) const {
    return std::max(0.f, std::exp(-alpha_ * d * d) - expv);
  }
  float alpha_, expX_, expY_;
};

std::unique_ptr<Filter> CreateGaussianFilter(const ParamSet &params, std::vector<FilterProblem> *problems) {
  Vec2f radius = FilterRadiusParam(params, "gaussian", 2.f, problems);
  float alpha = params.GetFloat("alpha", 2.f);
  // exp(-alpha x^2) - exp(-alpha r^2) is 0 or negative everywhere (clamped
  // to 0: a black image) unless alpha > 0.
  if (!(alpha > 0) || !std::isfinite(alpha)) {
    problems->push_back({"alpha", "gaussian filter: \"alpha\" must be a positive number (with alpha <= 0 every "
                                  "filter weight is 0); using 2"});
    alpha = 2.f;
  }
  return std::make_unique<GaussianFilter>(radius, alpha);
}

}  // namespace

LSC_REGISTER_PLUGIN(FilterRegistry, "gaussian", CreateGaussianFilter);

}  // namespace lsc
