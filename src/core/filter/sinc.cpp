// "sinc": separable Lanczos-windowed sinc, sinc(x) * sinc(x / tau) inside the
// radius (pbrt-v3's LanczosSincFilter; defaults radius 4, tau 3). Has
// negative lobes.
#include <cmath>

#include "filter/filter.h"

namespace lsc {
namespace {

class LanczosSincFilter final : public Filter {
 public:
  LanczosSincFilter(Vec2f radius, float tau) : Filter(radius), tau_(tau) {}
  float Evaluate(Vec2f p) const override {
    return WindowedSinc(p.x, radius.x) * WindowedSinc(p.y, radius.y);
  }

 private:
  static float Sinc(float x) {
    x = std::abs(x);
    if (x < 1e-5f) return 1;
    return std::sin(Pi * x) / (Pi * x);
  }
  float WindowedSinc(float x, float r) const {
    x = std::abs(x);
    if (x > r) return 0;
    return Sinc(x) * Sinc(x / tau_);
  }
  float tau_;
};

std::unique_ptr<Filter> CreateSincFilter(const ParamSet &params, std::vector<FilterProblem> *problems) {
  Vec2f radius = FilterRadiusParam(params, "sinc", 4.f, problems);
  float tau = params.GetFloat("tau", 3.f);
  // sinc(x / tau): tau 0 makes every weight NaN (an all-NaN image). A
  // negative tau is the same filter as its absolute value, as in pbrt-v3.
  if (!(std::abs(tau) > 0)) {
    problems->push_back({"tau", "sinc filter: \"tau\" must not be 0 (every filter weight would be NaN); using 3"});
    tau = 3.f;
  }
  return std::make_unique<LanczosSincFilter>(radius, tau);
}

}  // namespace

LSC_REGISTER_PLUGIN(FilterRegistry, "sinc", CreateSincFilter);

}  // namespace lsc
