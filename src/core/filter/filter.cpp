#include "filter/filter.h"

#include <cmath>
#include <cstdio>

namespace lsc {

Vec2f FilterRadiusParam(const ParamSet &params, const char *filterName, float def,
                        std::vector<FilterProblem> *problems) {
  float r[2] = {params.GetFloat("xwidth", def), params.GetFloat("ywidth", def)};
  const char *names[2] = {"xwidth", "ywidth"};
  for (int i = 0; i < 2; ++i)
    if (!(r[i] > 0) || !(r[i] <= kMaxFilterRadius)) {
      char msg[256];
      std::snprintf(msg, sizeof msg,
                    "%s filter: \"%s\" (a radius) must be in (0, %g] pixels, got %g; using %g", filterName,
                    names[i], double(kMaxFilterRadius), double(r[i]), double(def));
      if (problems) problems->push_back({names[i], msg});
      r[i] = def;
    }
  return {r[0], r[1]};
}

}  // namespace lsc
