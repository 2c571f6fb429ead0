#include "filter/filter.h"

#include <cmath>
#include <cstdio>

namespace lsc {

Vec2f FilterRadiusParam(const ParamSet &params, const char *filterName, float def) {
  float r[2] = {params.GetFloat("xwidth", def), params.GetFloat("ywidth", def)};
  const char *names[2] = {"xwidth", "ywidth"};
  for (int i = 0; i < 2; ++i)
    if (!(r[i] > 0) || !std::isfinite(r[i])) {
      std::fprintf(stderr, "Warning: %s filter: \"%s\" must be a positive number (got %g); using %g.\n",
                   filterName, names[i], double(r[i]), double(def));
      r[i] = def;
    }
  return {r[0], r[1]};
}

}  // namespace lsc
