#include "lsc/metric_table.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

namespace lsc {

const std::vector<MetricSpec> &MetricTable() {
  static const std::vector<MetricSpec> table = {
      {"meanDeltaE", "mean deltaE", "max-mean-deltae", "mean CIELAB deltaE76 bound (default 1.0; 0 disables)", 3,
       &MetricValues::meanDeltaE, &Bounds::useMeanDeltaE, &Bounds::maxMeanDeltaE},
      {"p99DeltaE", "p99 deltaE", "max-p99-deltae", "99th-percentile deltaE76 bound (default 2.3; 0 disables)", 3,
       &MetricValues::p99DeltaE, &Bounds::useP99DeltaE, &Bounds::maxP99DeltaE},
      {"relL1", "relative L1", "max-rel-l1", "HDR relative L1 bound, sum|T-C|/sum|T| (default 0.02; 0 disables)", 4,
       &MetricValues::relL1, &Bounds::useRelL1, &Bounds::maxRelL1},
      {"maxTileMeanDeltaE", "tile mean deltaE", "max-tile-deltae",
       "bound on every 16x16 tile's mean deltaE (default off; see also tile-factor)", 3,
       &MetricValues::maxTileMeanDeltaE, &Bounds::useTileMeanDeltaE, &Bounds::maxTileMeanDeltaE},
      {"maskMaxWeightedDeltaE", "mask weighted deltaE", "mask-max-deltae",
       "bound on weight x deltaE over the mask's pixels (default 0.5; needs --lsc-mask)", 3,
       &MetricValues::maskMaxWeightedDeltaE, &Bounds::useMaskDeltaE, &Bounds::maxMaskDeltaE, /*always=*/false},
      {"simpleDifference", "simple difference", "max-simple-difference",
       "the thesis's mean absolute display-luminance difference as a bound (default off)", 6,
       &MetricValues::simpleDifference, &Bounds::useSimpleDifference, &Bounds::maxSimpleDifference},
      {"luminanceMSE", "luminance MSE", "max-luminance-mse", "the thesis's display-luminance MSE as a bound (default off)",
       8, &MetricValues::luminanceMSE, &Bounds::useLuminanceMSE, &Bounds::maxLuminanceMSE},
      {"relMSE", "relMSE", "max-rel-mse", "pbrt's relMSE, mean (C-T)^2/(T^2+0.01), as a bound (default off)", 6,
       &MetricValues::relMSE, &Bounds::useRelMSE, &Bounds::maxRelMSE},
  };
  return table;
}

void Bounds::Validate() const {
  for (const MetricSpec &m : MetricTable()) {
    const float v = this->*m.bound;
    if (this->*m.use && !(v > 0 && std::isfinite(v)))
      throw std::invalid_argument(std::string("LSC bound ") + m.label + " (--lsc-" + m.flag +
                                  ") must be a finite value > 0 (got " + std::to_string(v) + ")");
  }
  if (useTileMeanDeltaE && tileSize < 1) throw std::invalid_argument("LSC tile size must be >= 1");
}

bool MetricValues::Within(const Bounds &b) const {
  for (const MetricSpec &m : MetricTable())
    if (m.Active(b, this) && !(this->*m.value <= double(b.*m.bound))) return false;
  return true;
}

std::string MetricValues::Violations(const Bounds &b) const {
  std::ostringstream os;
  for (const MetricSpec &m : MetricTable())
    if (m.Active(b, this) && !(this->*m.value <= double(b.*m.bound))) {
      if (os.tellp() > 0) os << "; ";
      os << m.label << " " << this->*m.value << " > " << b.*m.bound;
    }
  return os.str();
}

double BoundsRatio(const MetricValues &v, const Bounds &b) {
  double r = 0;
  for (const MetricSpec &m : MetricTable())
    if (m.Active(b, &v)) {
      const double x = v.*m.value / std::max(1e-30, double(b.*m.bound));
      r = std::max(r, std::isnan(x) ? INFINITY : x);
    }
  return r;
}

std::string FormatMetrics(const MetricValues &v, const Bounds &b) {
  std::ostringstream os;
  char buf[96];
  for (const MetricSpec &m : MetricTable())
    if (m.Active(b, &v)) {
      std::snprintf(buf, sizeof buf, "%s %.*f (<= %g)", m.label, m.digits, v.*m.value, double(b.*m.bound));
      if (os.tellp() > 0) os << ", ";
      os << buf;
    }
  return os.str();
}

}  // namespace lsc
