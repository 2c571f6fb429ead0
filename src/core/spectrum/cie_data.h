// Tabulated CIE data (generated: see cie_data.cpp and scripts/gen_cie_tables.py).
#pragma once

namespace lsc {

// CIE 1931 2-degree colour matching functions, 1 nm steps from 360 to 830 nm
// (the sampling pbrt-v3 uses).
inline constexpr int kCieSamples = 471;
inline constexpr float kCieLambdaMin = 360.f, kCieLambdaMax = 830.f;
// pbrt-v3's normalisation constant: the integral of y-bar (1 nm Riemann sum).
inline constexpr float kCieYIntegral = 106.856895f;
extern const float kCieX[kCieSamples], kCieY[kCieSamples], kCieZ[kCieSamples];
inline float CieLambda(int i) { return kCieLambdaMin + float(i); }

// CIE standard illuminant D65, relative spectral power, 5 nm steps.
extern const float kCieD65FirstLambda, kCieD65Step;
extern const int kCieD65Count;
extern const float kCieD65[];

}  // namespace lsc
