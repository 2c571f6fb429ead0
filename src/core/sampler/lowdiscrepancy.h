// Low-discrepancy building blocks shared by the halton, sobol, 02sequence and
// maxmindist samplers: radical inverses (optionally with digit
// permutations), Sobol' generator matrices, Gray-code (0,2)-sequence
// generation with random digital scrambling, and the inverse mapping from a
// pixel + sample number to a global Sobol' index. Semantics follow pbrt-v3.
#pragma once
#include <algorithm>
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "math/vecmath.h"
#include "sampler/rng.h"

namespace lsc {

// ---- Radical inverse (Halton) ----------------------------------------------
inline constexpr int kPrimeTableSize = 1000;
int Prime(int index);      // Prime(0) == 2
int PrimeSum(int index);   // sum of the primes before Prime(index)

// Digits of `a` in base Prime(baseIndex) mirrored about the radix point.
float RadicalInverse(int baseIndex, uint64_t a);
// Same with every digit d replaced by perm[d] (also the infinitely many
// trailing zero digits, which contribute perm[0] / (base - 1) ulps).
float ScrambledRadicalInverse(int baseIndex, uint64_t a, const uint16_t *perm);
// The same value, two digits per step: pairPerm[r] (r < base^2) is
// perm[r % base] * base + perm[r / base], the two permuted digits of r in
// reversed order (PairPermutation builds it). Bit-identical to the above;
// for the small bases (up to kMaxPairBase), which have the most digits.
inline constexpr int kMaxPairBase = 61;
inline constexpr int kPairBaseCount = 18;       // the primes 2..61
inline constexpr int kPairTableEntries = 20477;  // sum of their squares (40 KB)
float ScrambledRadicalInverse(int baseIndex, uint64_t a, const uint16_t *perm, const uint16_t *pairPerm);
void PairPermutation(int base, const uint16_t *perm, uint16_t *pairPerm);
// The inverse of the radical inverse for `nDigits` digits: maps the digit
// reversal back to an integer.
uint64_t InverseRadicalInverse(uint64_t inverse, int base, int nDigits);
// One random permutation of {0..b-1} per prime base b, concatenated (use
// PrimeSum(i) as the offset of dimension i's table), drawn as pbrt-v3 does.
std::vector<uint16_t> ComputeRadicalInversePermutations(RNG &rng);

// What the scrambled radical inverse of one dimension needs, in one place
// (LazyRadicalInversePermutations::Dim): its base, the magic numbers of
// its division by base and base^2, the permutation and pair table, 1 /
// base and the trailing digits' share perm[0] / (base - 1) ulps as
// ScrambledRadicalInverse computes it.
struct RadicalInverseDim {
  uint64_t base = 0, magic = 0, magic2 = 0;
  const uint16_t *perm = nullptr, *pairs = nullptr;
  float invBase = 0, tail = 0;
};
namespace radical_inverse_detail {

// Splits off the lowest base-`base` digit of *a: returns it and leaves the
// quotient in *a. Values below 2^32 use Lemire, Kaser and Kurz's exact
// division by multiplication ("Faster Remainder by Direct Computation",
// 2019): for 32-bit n, n / d == (ceil(2^64 / d) * n) >> 64 (magic). Larger
// values (indices beyond 2^32) take the plain division; the digits are the
// same.
inline uint64_t DigitStep(uint64_t *a, uint64_t base, uint64_t magic) {
  uint64_t q;
  if (*a <= UINT32_MAX) q = uint64_t((unsigned __int128)magic * *a >> 64);
  else q = *a / base;
  uint64_t digit = *a - q * base;
  *a = q;
  return digit;
}

// The digits of a in base d.base, each replaced by d.perm[digit] (itself
// when !kPermuted), in reversed order as an integer; *invBaseN = 1 /
// base^(number of digits), multiplied up digit by digit. With d.pairs
// (PairPermutation of the permutation) two digits are taken per step while
// at least two remain: the same integer and the same float products.
template <bool kPermuted>
inline uint64_t ReverseDigits(const RadicalInverseDim &d, uint64_t a, float *invBaseN) {
  const uint64_t base = d.base;
  const float invBase = d.invBase;
  uint64_t reversed = 0;
  float inv = 1;
  if (d.pairs) {
    const uint64_t base2 = base * base;
    while (a >= base) {
      uint64_t r = DigitStep(&a, base2, d.magic2);
      reversed = reversed * base2 + d.pairs[r];
      inv *= invBase;
      inv *= invBase;
    }
  }
  while (a) {
    uint64_t digit = DigitStep(&a, base, d.magic);
    if constexpr (kPermuted) digit = d.perm[digit];
    reversed = reversed * base + digit;
    inv *= invBase;
  }
  *invBaseN = inv;
  return reversed;
}

}  // namespace radical_inverse_detail

// ScrambledRadicalInverse(dim, a, perm, pairs) from d = Dim(dim): the same
// digit loop inline, with no table or permutation look-up per call (the
// halton sampler's Get1D / Get2D). Bit-identical.
inline float ScrambledRadicalInverse(const RadicalInverseDim &d, uint64_t a) {
  float inv;
  const uint64_t reversed = radical_inverse_detail::ReverseDigits<true>(d, a, &inv);
  return std::min(inv * (float(reversed) + d.tail), OneMinusEpsilon);
}

// The same tables, drawn on demand: dimension d's permutation is the one
// ComputeRadicalInversePermutations(rng) would give (the generator is
// consumed base by base in the same order), but only the dimensions a
// render asks for are drawn. A render uses tens of dimensions; drawing all
// 1000 (3.7M values, 7 MB) cost more start-up time than the whole image of
// a small scene. Thread-safe: readers of dimensions already drawn take no lock.
class LazyRadicalInversePermutations {
 public:
  explicit LazyRadicalInversePermutations(const RNG &rng);
  // Permutation of the digits of base Prime(dim), dim < kPrimeTableSize.
  const uint16_t *ForDimension(int dim) const {
    if (dim >= ready_.load(std::memory_order_acquire)) DrawUpTo(dim);
    return &perms_[offsets_[size_t(dim)]];
  }
  // Its pair table (PairPermutation) when Prime(dim) <= kMaxPairBase, else
  // nullptr; draws the permutation first like ForDimension.
  const uint16_t *PairsForDimension(int dim) const {
    if (dim >= ready_.load(std::memory_order_acquire)) DrawUpTo(dim);
    return dim < kPairBaseCount ? &pairs_[pairOffsets_[size_t(dim)]] : nullptr;
  }
  // Everything ScrambledRadicalInverse(const RadicalInverseDim &, a) needs
  // for dimension dim (drawn first like ForDimension).
  const RadicalInverseDim &Dim(int dim) const {
    if (dim >= ready_.load(std::memory_order_acquire)) DrawUpTo(dim);
    return dims_[size_t(dim)];
  }

 private:
  void DrawUpTo(int dim) const;
  mutable std::mutex mutex_;
  mutable RNG rng_;
  mutable std::atomic<int> ready_{0};  // dimensions [0, ready_) are drawn
  std::unique_ptr<uint16_t[]> perms_;  // uninitialised beyond them (never touched)
  std::array<uint32_t, kPrimeTableSize> offsets_;  // PrimeSum(dim): where dim's table starts
  mutable std::array<uint16_t, kPairTableEntries> pairs_;
  std::array<uint32_t, kPairBaseCount> pairOffsets_;
  std::unique_ptr<RadicalInverseDim[]> dims_;  // filled as dimensions are drawn
};

// ---- Sobol' ------------------------------------------------------------------
inline constexpr int kNumSobolDimensions = 1024;  // as pbrt-v3
inline constexpr int kSobolMatrixSize = 52;       // columns: indices < 2^52
// The 32-bit generator matrix of a dimension, column c = contribution of
// index bit c. Dimension 0 is van der Corput (bit reversal).
const uint32_t *SobolMatrix(int dimension);
// The Sobol' sample of `index` in `dimension`, XOR-scrambled.
float SobolSampleFloat(uint64_t index, int dimension, uint32_t scramble = 0);

// Enumerates the Sobol' points that fall into one pixel of a 2^m x 2^m grid
// (the first two dimensions scaled by 2^m): Index(frame, p) is the global
// index of the frame-th such point. This is the linear-algebra construction of
// Gruenschloss et al. ("Enumerating quasi-Monte Carlo point sequences in
// elementary intervals", 2012) that pbrt-v3's SobolIntervalToIndex tables
// encode; here the GF(2) matrices are derived at construction.
class SobolIntervalMapping {
 public:
  explicit SobolIntervalMapping(int log2Resolution = 0);
  uint64_t Index(uint64_t frame, int px, int py) const;
  int Log2Resolution() const { return m_; }

 private:
  int m_ = 0;
  uint64_t frameColumns_[64] = {};  // pixel bits flipped by each frame bit
  uint64_t inverseColumns_[64] = {};  // index bits that produce one pixel bit
};

// ---- (0,2)-sequence for pixel samplers ------------------------------------
// Generates n points of a Gray-code enumerated (0,1)/(0,2)-sequence with
// generator matrices C, XOR-scrambled.
void GrayCodeSample(const uint32_t *C, uint32_t n, uint32_t scramble, float *p);
void GrayCodeSample(const uint32_t *C0, const uint32_t *C1, uint32_t n, uint32_t scramble0,
                    uint32_t scramble1, Vec2f *p);
// nPixelSamples groups of nSamplesPerPixelSample scrambled van der Corput
// (1D) / Sobol' (2D) points with randomised order inside and across groups,
// drawn from rng as pbrt-v3's VanDerCorput / Sobol2D do.
void VanDerCorput(int nSamplesPerPixelSample, int nPixelSamples, float *samples, RNG &rng);
void Sobol2D(int nSamplesPerPixelSample, int nPixelSamples, Vec2f *samples, RNG &rng);

inline bool IsPowerOf2(int64_t v) { return v > 0 && (v & (v - 1)) == 0; }
inline int64_t RoundUpPow2(int64_t v) {
  if (v <= 1) return 1;
  int64_t p = 1;
  while (p < v) p <<= 1;
  return p;
}
inline int Log2Int(uint64_t v) { return v == 0 ? -1 : 63 - __builtin_clzll(v); }

}  // namespace lsc
