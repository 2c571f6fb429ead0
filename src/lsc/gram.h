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

// Cross-half version for two independent half-sample bases A and B:
// G = (B_A^T W B_B + B_B^T W B_A) / 2, b likewise with the residual target
// of the other half, c = r_A^T W r_B. Noise is independent between halves,
// so these are unbiased estimates of the noise-free normal equations: the
// plain Gram's diagonal carries each group's noise variance, which shrinks
// the fitted scales of noisy groups (errors-in-variables attenuation) and
// lets other groups absorb the noise. W comes from the mean of both targets.
GramSystem BuildLabWeightedGram(const DownsampledBasis &basisA, const DownsampledBasis *basisB,
                                const std::vector<int> &freeGroups, const std::vector<bool> &fixedGroups,
                                float exposure);

}  // namespace lsc
