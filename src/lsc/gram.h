// Gram matrices of light-group images in a linearised CIELAB lightness space
// (see sparse_solver.h for the weighting and why).
#pragma once
#include <vector>

#include "lsc/group_basis.h"
#include "lsc/nnls.h"

namespace lsc {

// Per-entry weight (dL*/dY)^2 at a target luminance (linear, before exposure).
double LabLightnessWeight(double targetLuminance, float exposure);

// Builds G = B_F^T W B_F, b = B_F^T W r, c = r^T W r over the basis entries,
// where F = freeGroups (in that order), the target t = sum of all groups and
// r = t - sum of the fixed groups (fixedGroups may be empty). Works for RGB
// and luminance bases. Parallel, blocked for cache, float dot products
// accumulated in double per block.
GramSystem BuildLabWeightedGram(const DownsampledBasis &basis, const std::vector<int> &freeGroups,
                                const std::vector<bool> &fixedGroups, float exposure);

}  // namespace lsc
