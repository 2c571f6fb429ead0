#include "sampler/lowdiscrepancy.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdlib>

#include "sampler/sobol_directions.h"

namespace lsc {

// ---- Primes -----------------------------------------------------------------
namespace {

struct PrimeTables {
  std::array<int, kPrimeTableSize> primes{};
  std::array<int, kPrimeTableSize> sums{};
  // ceil(2^64 / prime): with it, DigitStep divides 32-bit values by the
  // prime with one multiplication instead of a 64-bit division (the
  // radical inverses' hot loop is otherwise bound by the divider).
  std::array<uint64_t, kPrimeTableSize> magic{};
  std::array<float, kPrimeTableSize> invPrimes{};  // 1.f / float(prime), as the loops computed it
  // ceil(2^64 / prime^2) for the bases that have digit-pair tables, and
  // their tables without permutation (RadicalInverse's).
  std::array<uint64_t, kPrimeTableSize> magicSquared{};
  std::array<uint16_t, kPairTableEntries> identityPairs{};
  std::array<uint32_t, kPairBaseCount> pairOffsets{};
  PrimeTables() {
    int count = 0;
    for (int c = 2; count < kPrimeTableSize; ++c) {
      bool isPrime = true;
      for (int i = 0; i < count && primes[i] * primes[i] <= c; ++i)
        if (c % primes[i] == 0) { isPrime = false; break; }
      if (isPrime) primes[count++] = c;
    }
    int s = 0;
    for (int i = 0; i < kPrimeTableSize; ++i) { sums[i] = s; s += primes[i]; }
    for (int i = 0; i < kPrimeTableSize; ++i) {
      magic[i] = UINT64_MAX / uint64_t(primes[i]) + 1;
      invPrimes[i] = 1.f / float(primes[i]);
      if (i < kPairBaseCount) magicSquared[i] = UINT64_MAX / (uint64_t(primes[i]) * uint64_t(primes[i])) + 1;
    }
    if (primes[kPairBaseCount - 1] != kMaxPairBase || primes[kPairBaseCount] <= kMaxPairBase) std::abort();
    std::array<uint16_t, kMaxPairBase> identity{};
    for (int j = 0; j < kMaxPairBase; ++j) identity[size_t(j)] = uint16_t(j);
    uint32_t o = 0;
    for (int i = 0; i < kPairBaseCount; ++i) {
      pairOffsets[size_t(i)] = o;
      PairPermutation(primes[i], identity.data(), &identityPairs[o]);
      o += uint32_t(primes[i] * primes[i]);
    }
    if (o != kPairTableEntries) std::abort();
  }
};
const PrimeTables &Primes() {
  static const PrimeTables t;
  return t;
}

inline uint64_t ReverseBits64(uint64_t v) {
  v = ((v >> 1) & 0x5555555555555555ULL) | ((v & 0x5555555555555555ULL) << 1);
  v = ((v >> 2) & 0x3333333333333333ULL) | ((v & 0x3333333333333333ULL) << 2);
  v = ((v >> 4) & 0x0F0F0F0F0F0F0F0FULL) | ((v & 0x0F0F0F0F0F0F0F0FULL) << 4);
  v = ((v >> 8) & 0x00FF00FF00FF00FFULL) | ((v & 0x00FF00FF00FF00FFULL) << 8);
  v = ((v >> 16) & 0x0000FFFF0000FFFFULL) | ((v & 0x0000FFFF0000FFFFULL) << 16);
  return (v >> 32) | (v << 32);
}

// Dimension baseIndex's entry of the digit loop (radical_inverse_detail):
// the prime tables' base, magic numbers and 1 / base with perm and pairs.
inline RadicalInverseDim DimOf(const PrimeTables &t, int baseIndex, const uint16_t *perm, const uint16_t *pairs) {
  RadicalInverseDim d;
  d.base = uint64_t(t.primes[size_t(baseIndex)]);
  d.magic = t.magic[size_t(baseIndex)];
  d.magic2 = baseIndex < kPairBaseCount ? t.magicSquared[size_t(baseIndex)] : 0;
  d.perm = perm;
  d.pairs = pairs;
  d.invBase = t.invPrimes[size_t(baseIndex)];
  return d;
}

}  // namespace

int Prime(int index) { return Primes().primes[size_t(index)]; }
int PrimeSum(int index) { return Primes().sums[size_t(index)]; }

float RadicalInverse(int baseIndex, uint64_t a) {
  if (baseIndex == 0) {
    // Exact in double, then rounded once to float (as pbrt-v3); the clamp
    // keeps the rare round-up to 1.0 out of [0, 1).
    float v = float(double(ReverseBits64(a)) * 0x1p-64);
    return std::min(v, OneMinusEpsilon);
  }
  const PrimeTables &t = Primes();
  const uint16_t *pairs = baseIndex < kPairBaseCount ? &t.identityPairs[t.pairOffsets[size_t(baseIndex)]] : nullptr;
  float invBaseN;
  uint64_t reversedDigits = radical_inverse_detail::ReverseDigits<false>(DimOf(t, baseIndex, nullptr, pairs), a,
                                                                         &invBaseN);
  return std::min(float(reversedDigits) * invBaseN, OneMinusEpsilon);
}

float ScrambledRadicalInverse(int baseIndex, uint64_t a, const uint16_t *perm) {
  return ScrambledRadicalInverse(baseIndex, a, perm, nullptr);
}

LazyRadicalInversePermutations::LazyRadicalInversePermutations(const RNG &rng)
    : rng_(rng),
      perms_(new uint16_t[size_t(PrimeSum(kPrimeTableSize - 1) + Prime(kPrimeTableSize - 1))]),
      dims_(new RadicalInverseDim[kPrimeTableSize]) {
  for (int i = 0; i < kPrimeTableSize; ++i) offsets_[size_t(i)] = uint32_t(PrimeSum(i));
  uint32_t o = 0;
  for (int i = 0; i < kPairBaseCount; ++i) {
    pairOffsets_[size_t(i)] = o;
    o += uint32_t(Prime(i) * Prime(i));
  }
  if (o != pairs_.size()) std::abort();  // kPairTableEntries does not match kPairBaseCount
}

void LazyRadicalInversePermutations::DrawUpTo(int dim) const {
  std::lock_guard<std::mutex> lock(mutex_);
  for (int i = ready_.load(std::memory_order_relaxed); i <= dim; ++i) {
    uint16_t *p = &perms_[offsets_[size_t(i)]];
    const int b = Prime(i);
    for (int j = 0; j < b; ++j) p[j] = uint16_t(j);
    Shuffle(p, b, 1, rng_);
    if (i < kPairBaseCount) PairPermutation(b, p, &pairs_[pairOffsets_[size_t(i)]]);
    RadicalInverseDim &d = dims_[size_t(i)];
    d = DimOf(Primes(), i, p, i < kPairBaseCount ? &pairs_[pairOffsets_[size_t(i)]] : nullptr);
    d.tail = d.invBase * float(p[0]) / (1 - d.invBase);  // as ScrambledRadicalInverse's
    ready_.store(i + 1, std::memory_order_release);
  }
}

void PairPermutation(int base, const uint16_t *perm, uint16_t *pairPerm) {
  for (int r = 0; r < base * base; ++r) pairPerm[r] = uint16_t(perm[r % base] * base + perm[r / base]);
}

float ScrambledRadicalInverse(int baseIndex, uint64_t a, const uint16_t *perm, const uint16_t *pairPerm) {
  const PrimeTables &t = Primes();
  const float invBase = t.invPrimes[size_t(baseIndex)];
  float invBaseN;
  uint64_t reversedDigits = radical_inverse_detail::ReverseDigits<true>(DimOf(t, baseIndex, perm, pairPerm), a,
                                                                        &invBaseN);
  return std::min(invBaseN * (float(reversedDigits) + invBase * float(perm[0]) / (1 - invBase)),
                  OneMinusEpsilon);
}

uint64_t InverseRadicalInverse(uint64_t inverse, int base, int nDigits) {
  uint64_t index = 0;
  for (int i = 0; i < nDigits; ++i) {
    uint64_t digit = inverse % uint64_t(base);
    inverse /= uint64_t(base);
    index = index * uint64_t(base) + digit;
  }
  return index;
}

std::vector<uint16_t> ComputeRadicalInversePermutations(RNG &rng) {
  std::vector<uint16_t> perms(size_t(PrimeSum(kPrimeTableSize - 1) + Prime(kPrimeTableSize - 1)));
  uint16_t *p = perms.data();
  for (int i = 0; i < kPrimeTableSize; ++i) {
    int b = Prime(i);
    for (int j = 0; j < b; ++j) p[j] = uint16_t(j);
    Shuffle(p, b, 1, rng);
    p += b;
  }
  return perms;
}

// ---- Sobol' generator matrices -----------------------------------------------
namespace {

// Columns of every dimension's generator matrix, built from the Joe-Kuo
// polynomials and initial direction numbers with the Bratley-Fox recurrence
//   m_j = 2^s m_{j-s} ^ m_{j-s} ^ sum_{k=1}^{s-1} a_k 2^k m_{j-k}
// in 52-bit precision (direction number v_j = m_j / 2^j); column j-1 holds
// the top 32 bits of v_j, so columns >= 32 are not zero: their high bits
// still reach the 32-bit output (pbrt-v3's SobolMatrices32 are the same).
std::vector<uint32_t> BuildSobolMatrices() {
  constexpr int B = kSobolMatrixSize;
  std::vector<uint32_t> mat(size_t(kNumSobolDimensions) * B, 0u);
  for (int c = 0; c < 32; ++c) mat[size_t(c)] = 1u << (31 - c);
  size_t mOffset = 0;
  for (int d = 1; d < kNumSobolDimensions && d < kSobolDirectionDimensions; ++d) {
    uint32_t poly = kSobolPolynomials[d - 1];
    int s = Log2Int(poly);
    uint64_t m[B + 1] = {};
    for (int j = 1; j <= s && j <= B; ++j) m[j] = kSobolInitialM[mOffset + size_t(j - 1)];
    mOffset += size_t(s);
    for (int j = s + 1; j <= B; ++j) {
      uint64_t v = (m[j - s] << s) ^ m[j - s];
      for (int k = 1; k < s; ++k)
        if ((poly >> (s - k)) & 1u) v ^= m[j - k] << k;
      m[j] = v;
    }
    uint32_t *col = &mat[size_t(d) * B];
    for (int j = 1; j <= B; ++j) col[j - 1] = j <= 32 ? uint32_t(m[j] << (32 - j)) : uint32_t(m[j] >> (j - 32));
  }
  return mat;
}

const std::vector<uint32_t> &SobolMatrices() {
  static const std::vector<uint32_t> m = BuildSobolMatrices();
  return m;
}

}  // namespace

const uint32_t *SobolMatrix(int dimension) {
  return &SobolMatrices()[size_t(dimension) * kSobolMatrixSize];
}

float SobolSampleFloat(uint64_t index, int dimension, uint32_t scramble) {
  const uint32_t *C = SobolMatrix(dimension);
  uint32_t v = scramble;
  // Only the set bits of the index select columns. Visiting them by their
  // position (count trailing zeros, clear the lowest) instead of testing
  // every bit removes a data-dependent branch per bit: index bits are
  // close to random, the mispredictions made this the path tracer's
  // hottest function (16 % of the refs cornell box's time).
  if (kSobolMatrixSize < 64) index &= (uint64_t(1) << kSobolMatrixSize) - 1;
  for (; index != 0; index &= index - 1) v ^= C[__builtin_ctzll(index)];
  return std::min(float(v) * 0x1p-32f, OneMinusEpsilon);
}

SobolIntervalMapping::SobolIntervalMapping(int log2Resolution) : m_(log2Resolution) {
  const int m = m_;
  if (m <= 0) return;
  const uint32_t *C0 = SobolMatrix(0), *C1 = SobolMatrix(1);
  // The pixel of a point as a 2m-bit word t = (px << m) | py, where px / py
  // are the top m bits of dimensions 0 / 1. Both are linear in the index bits.
  auto pixelBitsOfIndexBit = [&](int bit) -> uint64_t {
    if (bit >= kSobolMatrixSize) return 0;
    uint64_t px = C0[bit] >> (32 - m), py = C1[bit] >> (32 - m);
    return (px << m) | py;
  };
  // Frame bit c is index bit 2m + c.
  for (int c = 0; c + 2 * m < 64; ++c) frameColumns_[c] = pixelBitsOfIndexBit(2 * m + c);
  // Invert the 2m x 2m map from the low index bits to t by Gauss-Jordan
  // elimination over GF(2): rows pair an image t with the index bits giving it.
  const int n = 2 * m;
  std::vector<uint64_t> img(static_cast<size_t>(n)), pre(static_cast<size_t>(n));
  for (int k = 0; k < n; ++k) { img[size_t(k)] = pixelBitsOfIndexBit(k); pre[size_t(k)] = 1ull << k; }
  for (int bit = 0; bit < n; ++bit) {
    int pivot = -1;
    for (int r = bit; r < n; ++r)
      if ((img[size_t(r)] >> bit) & 1) { pivot = r; break; }
    if (pivot < 0) continue;  // cannot happen: the first two Sobol' dimensions form a (0,2)-sequence
    std::swap(img[size_t(pivot)], img[size_t(bit)]);
    std::swap(pre[size_t(pivot)], pre[size_t(bit)]);
    for (int r = 0; r < n; ++r)
      if (r != bit && ((img[size_t(r)] >> bit) & 1)) {
        img[size_t(r)] ^= img[size_t(bit)];
        pre[size_t(r)] ^= pre[size_t(bit)];
      }
  }
  for (int bit = 0; bit < n; ++bit) inverseColumns_[bit] = pre[size_t(bit)];
}

uint64_t SobolIntervalMapping::Index(uint64_t frame, int px, int py) const {
  const int m = m_;
  if (m <= 0) return frame;  // one pixel: every point is in it
  uint64_t index = m < 32 ? frame << (2 * m) : 0;
  uint64_t delta = 0;
  // The set bits only (count trailing zeros, clear the lowest), as SobolSampleFloat.
  for (; frame; frame &= frame - 1) delta ^= frameColumns_[__builtin_ctzll(frame)];
  uint64_t t = ((uint64_t(uint32_t(px)) << m) | uint32_t(py)) ^ delta;
  for (; t; t &= t - 1) index ^= inverseColumns_[__builtin_ctzll(t)];
  return index;
}

// ---- (0,2)-sequence ---------------------------------------------------------
void GrayCodeSample(const uint32_t *C, uint32_t n, uint32_t scramble, float *p) {
  uint32_t v = scramble;
  for (uint32_t i = 0; i < n; ++i) {
    p[i] = std::min(float(v) * 0x1p-32f, OneMinusEpsilon);
    v ^= C[__builtin_ctz(i + 1)];
  }
}

void GrayCodeSample(const uint32_t *C0, const uint32_t *C1, uint32_t n, uint32_t scramble0,
                    uint32_t scramble1, Vec2f *p) {
  uint32_t v0 = scramble0, v1 = scramble1;
  for (uint32_t i = 0; i < n; ++i) {
    p[i].x = std::min(float(v0) * 0x1p-32f, OneMinusEpsilon);
    p[i].y = std::min(float(v1) * 0x1p-32f, OneMinusEpsilon);
    v0 ^= C0[__builtin_ctz(i + 1)];
    v1 ^= C1[__builtin_ctz(i + 1)];
  }
}

void VanDerCorput(int nSamplesPerPixelSample, int nPixelSamples, float *samples, RNG &rng) {
  uint32_t scramble = rng.UniformUInt32();
  int total = nSamplesPerPixelSample * nPixelSamples;
  GrayCodeSample(SobolMatrix(0), uint32_t(total), scramble, samples);
  for (int i = 0; i < nPixelSamples; ++i)
    Shuffle(samples + i * nSamplesPerPixelSample, nSamplesPerPixelSample, 1, rng);
  Shuffle(samples, nPixelSamples, nSamplesPerPixelSample, rng);
}

void Sobol2D(int nSamplesPerPixelSample, int nPixelSamples, Vec2f *samples, RNG &rng) {
  uint32_t s0 = rng.UniformUInt32();
  uint32_t s1 = rng.UniformUInt32();
  int total = nSamplesPerPixelSample * nPixelSamples;
  GrayCodeSample(SobolMatrix(0), SobolMatrix(1), uint32_t(total), s0, s1, samples);
  for (int i = 0; i < nPixelSamples; ++i)
    Shuffle(samples + i * nSamplesPerPixelSample, nSamplesPerPixelSample, 1, rng);
  Shuffle(samples, nPixelSamples, nSamplesPerPixelSample, rng);
}

}  // namespace lsc
