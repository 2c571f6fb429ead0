#include "lsc/scale_optimizer.h"

#include <stdexcept>

namespace lsc {

const ScaleOptimizerEntry &FindScaleOptimizer(const std::string &name) {
  if (const ScaleOptimizerEntry *e = ScaleOptimizerRegistry::Instance().Find(name)) return *e;
  throw std::invalid_argument("unknown LSC optimizer '" + name + "' (expected " + ScaleOptimizerNames() + ")");
}

std::string ScaleOptimizerNames() {
  std::string s;
  for (const std::string &n : ScaleOptimizerRegistry::Instance().Names()) s += (s.empty() ? "" : " | ") + n;
  return s;
}

}  // namespace lsc
