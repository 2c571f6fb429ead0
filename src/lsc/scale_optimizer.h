// ScaleOptimizer: what every LSC optimizer is, and the registry of them by
// the name a user gives (--lsc-optimizer NAME, "string lsc.optimizer").
//
//   sparse  SparseScaleSolver (sparse_solver.h): sparse non-negative regression
//           on a perceptual surrogate, with checks on the pixels (default)
//   ga      GeneticScaleOptimizer (ga_optimizer.h): the thesis's genetic algorithm
//
// An optimizer registers itself from its own .cpp file with its settings
// (their names are --lsc-<name> flags and "lsc.<name>" scene parameters) and
// a factory, so the cleaner, the settings and the report never name one:
//
//   LSC_REGISTER_PLUGIN(ScaleOptimizerRegistry, "ga", ScaleOptimizerEntry{...});
#pragma once
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "lsc/scale_problem.h"
#include "util/registry.h"

namespace lsc {

class ScaleOptimizer {
 public:
  virtual ~ScaleOptimizer() = default;
  // The answer's scales, its checks' verdict on the search data, and the
  // other answers it accepted on the way (ScaleSolution::frontier).
  virtual ScaleSolution Solve(const ScaleProblem &problem) const = 0;
};

// Setting values as given: (name, value), in order.
using SettingValues = std::vector<std::pair<std::string, std::string>>;

struct OptimizerSetting {
  std::string name;  // without the "lsc-" prefix: "ga-generations"
  std::string help;
};

struct ScaleOptimizerEntry {
  std::string help;                        // one line for --help
  std::vector<OptimizerSetting> settings;  // the settings it understands
  // Creates the optimizer from values of its own settings. Throws
  // std::invalid_argument naming the setting on a malformed value.
  std::function<std::unique_ptr<ScaleOptimizer>(const SettingValues &, const ProgressCallback &)> create;
  // The report's words for its trace: what one iteration is, and what the
  // trace's value is.
  std::string iterationLabel = "iteration", valueLabel = "objective";
};

using ScaleOptimizerRegistry = Registry<ScaleOptimizerEntry>;

// The registered entry `name`; throws std::invalid_argument listing the
// registered names when there is none.
const ScaleOptimizerEntry &FindScaleOptimizer(const std::string &name);
// "ga | sparse"
std::string ScaleOptimizerNames();

}  // namespace lsc
