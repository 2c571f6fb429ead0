// pbrt-v3's procedural noise: improved Perlin noise on the classic
// 256-entry permutation (Perlin's reference implementation), and the
// band-limited sums built on it (FBm, Turbulence) whose octave count is
// reduced where the screen-space footprint (dpdx, dpdy) is large, exactly as
// pbrt-v3 does, so procedural textures match it pixel for pixel.
#pragma once
#include "math/vecmath.h"

namespace lsc {

// Gradient noise in [-1, 1]; 0 at integer lattice points.
float Noise(float x, float y = .5f, float z = .5f);
inline float Noise(const Vec3f &p) { return Noise(p.x, p.y, p.z); }

// Fractional Brownian motion: sum of octaves of Noise at frequencies
// 1.99^i with weights omega^i, at most maxOctaves of them.
float FBm(const Vec3f &p, const Vec3f &dpdx, const Vec3f &dpdy, float omega, int maxOctaves);
// Like FBm with |Noise|; the octaves cut by the footprint add their mean 0.2.
float Turbulence(const Vec3f &p, const Vec3f &dpdx, const Vec3f &dpdy, float omega, int maxOctaves);

// The permutation table (256 entries repeated once), exposed for tests.
const int *NoisePermutation();

}  // namespace lsc
