// Pixel reconstruction filters (pbrt-v3's box, triangle, gaussian, mitchell,
// sinc). Evaluate takes a point relative to the filter centre.
#pragma once
#include <memory>

#include "math/vecmath.h"
#include "parser/paramset.h"
#include "util/registry.h"

namespace lsc {

class Filter {
 public:
  explicit Filter(Vec2f radius) : radius(radius) {}
  virtual ~Filter() = default;
  virtual float Evaluate(Vec2f p) const = 0;
  const Vec2f radius;
};

// The "xwidth"/"ywidth" parameters (pbrt-v3 names; they are radii), with a
// warning on stderr and `def` for values that are not positive and finite.
Vec2f FilterRadiusParam(const ParamSet &params, const char *filterName, float def);

using FilterFactory = std::unique_ptr<Filter> (*)(const ParamSet &params);
using FilterRegistry = Registry<FilterFactory, struct FilterTag>;

}  // namespace lsc
