// PCG32 random number generator (O'Neill 2014, "PCG: A family of simple fast
// space-efficient statistically good algorithms"), with the same default
// state, stream and output mapping as pbrt-v3's RNG, so that a default-seeded
// generator yields pbrt-v3's sequence (used for Halton's digit permutations).
#pragma once
#include <cstdint>
#include <utility>

#include "math/warp.h"  // OneMinusEpsilon (one definition, so rng.h and warp.h can meet in a TU)

namespace lsc {

class RNG {
 public:
  static constexpr uint64_t kDefaultState = 0x853c49e6748fea9bULL;
  static constexpr uint64_t kDefaultStream = 0xda3e39cb94b95bdbULL;
  static constexpr uint64_t kMult = 0x5851f42d4c957f2dULL;

  RNG() = default;
  explicit RNG(uint64_t sequence) { SetSequence(sequence); }

  // Selects one of 2^63 streams and resets to its start (pbrt-v3 semantics;
  // `initState` is pcg32_srandom's first argument, pbrt-v3 fixes it).
  void SetSequence(uint64_t sequence, uint64_t initState = kDefaultState) {
    state_ = 0u;
    inc_ = (sequence << 1u) | 1u;
    UniformUInt32();
    state_ += initState;
    UniformUInt32();
  }

  uint32_t UniformUInt32() {
    uint64_t old = state_;
    state_ = old * kMult + inc_;
    uint32_t xorshifted = uint32_t(((old >> 18u) ^ old) >> 27u);
    uint32_t rot = uint32_t(old >> 59u);
    return (xorshifted >> rot) | (xorshifted << ((~rot + 1u) & 31));
  }
  // Uniform in [0, bound) without modulo bias.
  uint32_t UniformUInt32(uint32_t bound) {
    uint32_t threshold = (~bound + 1u) % bound;
    for (;;) {
      uint32_t r = UniformUInt32();
      if (r >= threshold) return r % bound;
    }
  }
  float UniformFloat() {
    float v = float(UniformUInt32()) * 0x1p-32f;
    return v < OneMinusEpsilon ? v : OneMinusEpsilon;
  }

  // Skips `delta` outputs in O(log delta) (Brown, "Random number generation
  // with arbitrary strides"), so a sample's stream can start at a fixed offset.
  void Advance(int64_t idelta) {
    uint64_t curMult = kMult, curPlus = inc_, accMult = 1u, accPlus = 0u;
    uint64_t delta = uint64_t(idelta);
    while (delta > 0) {
      if (delta & 1) {
        accMult *= curMult;
        accPlus = accPlus * curMult + curPlus;
      }
      curPlus = (curMult + 1) * curPlus;
      curMult *= curMult;
      delta /= 2;
    }
    state_ = accMult * state_ + accPlus;
  }

 private:
  uint64_t state_ = kDefaultState, inc_ = kDefaultStream;
};

// 64-bit finaliser (splitmix64 / Stafford's Mix13): turns structured inputs
// such as (pixel, seed) into well-spread stream selectors.
inline uint64_t MixBits(uint64_t v) {
  v ^= v >> 31;
  v *= 0x7fb5d329728ea185ULL;
  v ^= v >> 27;
  v *= 0x81dadef4bc2dd44dULL;
  v ^= v >> 33;
  return v;
}
inline uint64_t HashValues(uint64_t a, uint64_t b) {
  return MixBits(a ^ (MixBits(b) + 0x9e3779b97f4a7c15ULL + (a << 6) + (a >> 2)));
}
inline uint64_t HashValues(uint64_t a, uint64_t b, uint64_t c) { return HashValues(HashValues(a, b), c); }
inline uint64_t HashValues(uint64_t a, uint64_t b, uint64_t c, uint64_t d) {
  return HashValues(HashValues(a, b, c), d);
}

// A uniform value in [0, 1) that is a pure function of its arguments: the
// fallback for dimensions past a low-discrepancy table.
inline float HashedUniformFloat(uint64_t a, uint64_t b, uint64_t c) {
  float v = float(uint32_t(HashValues(a, b, c) >> 32)) * 0x1p-32f;
  return v < OneMinusEpsilon ? v : OneMinusEpsilon;
}

// Fisher-Yates shuffle of `count` blocks of `nDimensions` values, consuming
// the generator exactly as pbrt-v3's Shuffle does.
template <typename T>
void Shuffle(T *samples, int count, int nDimensions, RNG &rng) {
  for (int i = 0; i < count; ++i) {
    int other = i + int(rng.UniformUInt32(uint32_t(count - i)));
    for (int j = 0; j < nDimensions; ++j)
      std::swap(samples[nDimensions * i + j], samples[nDimensions * other + j]);
  }
}

}  // namespace lsc
