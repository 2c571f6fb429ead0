// Joe-Kuo Sobol' initial direction numbers (generated table, see
// sobol_directions.cpp and scripts/gen_sobol_directions.py).
#pragma once
#include <cstdint>

namespace lsc {
// Number of dimensions covered, including dimension 0 (van der Corput),
// which has no table entry.
extern const int kSobolDirectionDimensions;
// Primitive polynomial of dimension d (1-based into this array: entry d-1).
extern const uint32_t kSobolPolynomials[];
// Initial direction numbers m_1..m_s of each dimension, concatenated.
extern const uint32_t kSobolInitialM[];
}  // namespace lsc
