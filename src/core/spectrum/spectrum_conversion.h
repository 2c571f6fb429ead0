// Conversion of the spectral parameter forms of pbrt-v3 scene files to RGB
// Spectrum values, as pbrt-v3's default RGBSpectrum build does at parse time:
//   "rgb"/"color" [r g b]        as is
//   "xyz" [x y z]                 XYZ -> linear sRGB (pbrt-v3's XYZToRGB)
//   "blackbody" [T scale ...]     Planck's law normalised to a peak of 1, times scale
//   "spectrum" [l0 v0 l1 v1 ...]  inline (wavelength nm, value) pairs
//   "spectrum" "file.spd"         pairs read from a file (relative to the scene directory)
//   "spectrum" "metal-Cu-eta"     pbrt-v4 named spectra (those lsc has data for)
// Sampled spectra become RGB like pbrt-v3's RGBSpectrum::FromSampled: the
// piecewise-linear spectrum (constant beyond its end points) is weighted by
// the CIE 1931 matching functions at 1 nm from 360 to 830 nm, normalised by
// the y-bar integral, and the XYZ result converted to RGB. In this RGB mode
// pbrt-v3 converts reflectances and illuminants the same way (FromSampled has
// no spectrum-type argument), and so does lsc.
#pragma once
#include <algorithm>
#include <string>
#include <string_view>
#include <vector>

#include "parser/paramset.h"
#include "spectrum/spectrum.h"

namespace lsc {

// Linear sRGB (Rec. 709 primaries, D65 white) <-> CIE XYZ, pbrt-v3's matrices.
Spectrum XYZToRGB(float x, float y, float z);
void RGBToXYZ(const Spectrum &rgb, float xyz[3]);

// pbrt-v3's InterpolateSpectrumSamples: lambda ascending, n >= 1.
float InterpolateSpectrumSamples(const float *lambda, const float *values, int n, float l);
// XYZ of a sampled spectrum (sorted by wavelength first if needed).
void SampledToXYZ(const float *lambda, const float *values, int n, float xyz[3]);
// pbrt-v3's RGBSpectrum::FromSampled.
Spectrum SpectrumFromSampled(const float *lambda, const float *values, int n);
inline Spectrum SpectrumFromSampled(const std::vector<float> &lambda, const std::vector<float> &values) {
  return SpectrumFromSampled(lambda.data(), values.data(), int(std::min(lambda.size(), values.size())));
}

// Planck's law: spectral radiance at wavelength lambdaNm (nm) of a blackbody
// at temperature T (K), W / (m^2 sr m). 0 for T <= 0.
double Blackbody(double lambdaNm, double T);
// RGB of the blackbody spectrum of temperature T scaled to a peak of 1 (at
// Wien's wavelength 2.8977721e-3 m K / T), pbrt-v3's "blackbody" [T 1].
Spectrum BlackbodyNormalized(float T);

// Reads an .spd file: whitespace-separated numbers, '#' starts a comment to
// the end of the line, read as (wavelength nm, value) pairs and sorted by
// wavelength. On failure returns false and sets *error to
// "file:line:column: ..." (or "file: ..." for whole-file problems).
bool ReadSpectrumFile(const std::string &path, std::vector<float> *lambda, std::vector<float> *values,
                      std::string *error);

// pbrt-v4 named spectra. Returns true and the samples when lsc has data for
// `name`. IsPbrtV4SpectrumName tells whether the name is one pbrt-v4 knows
// (so that a missing one is reported as "not available" rather than as a
// missing file).
bool GetNamedSpectrum(std::string_view name, std::vector<float> *lambda, std::vector<float> *values);
bool IsPbrtV4SpectrumName(std::string_view name);
std::vector<std::string> AvailableNamedSpectra();

// Converts the spectrum-typed parameter `name` (rgb/color/xyz/blackbody/
// spectrum). Returns false with *error empty when there is no such parameter,
// false with *error set when it is malformed (nothing written to *out), true
// on success. File names resolve against searchDirectory unless absolute.
bool ParamSpectrum(const ParamSet &params, std::string_view name, Spectrum *out,
                   const std::string &searchDirectory, std::string *error);
// The (wavelength, value) samples of a "spectrum" / "blackbody" parameter
// before any RGB conversion, for consumers that need a spectral quantity at a
// wavelength (e.g. an index of refraction such as "glass-BK7", whose RGB
// conversion is meaningless). Same return convention as ParamSpectrum; rgb
// and xyz parameters are an error here.
bool ParamSpectrumSamples(const ParamSet &params, std::string_view name, std::vector<float> *lambda,
                          std::vector<float> *values, const std::string &searchDirectory,
                          std::string *error);
// The same for one parameter already found.
bool ConvertSpectrumParam(const Param &param, Spectrum *out, const std::string &searchDirectory,
                          std::string *error);

}  // namespace lsc
