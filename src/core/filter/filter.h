// Pixel reconstruction filters (pbrt-v3's box, triangle, gaussian, mitchell,
// sinc). Evaluate takes a point relative to the filter centre.
#pragma once
#include <memory>
#include <string>
#include <vector>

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

// A parameter value a filter cannot use; the builder reports it as an
// error at the parameter (file:line) and the filter uses its default.
struct FilterProblem {
  std::string param, message;
};

// The film splats a sample over at most 64 pixels per axis (light_group_film.cpp),
// so a filter reaches at most 31.5 pixels from its centre. Wider filters
// would be cut off silently, and their tiles and sample bounds grow with the
// width (a width of 1e6 made every tile the whole film).
constexpr float kMaxFilterRadius = 31.5f;

// The "xwidth"/"ywidth" parameters (pbrt-v3 names; they are radii); values
// that are not in (0, kMaxFilterRadius] give a problem and `def`.
Vec2f FilterRadiusParam(const ParamSet &params, const char *filterName, float def,
                        std::vector<FilterProblem> *problems);

using FilterFactory = std::unique_ptr<Filter> (*)(const ParamSet &params, std::vector<FilterProblem> *problems);
using FilterRegistry = Registry<FilterFactory, struct FilterTag>;

}  // namespace lsc
