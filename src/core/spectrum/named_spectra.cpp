// pbrt-v4's named spectra, as far as lsc has trustworthy data for them:
//
//  * metal-Cu-eta / metal-Cu-k: copper, the 56-sample table (298-887 nm)
//    that pbrt-v3 uses as the metal material's default, derived from Johnson
//    & Christy's measurements (Phys. Rev. B 6, 1972). Check: its RGB
//    conversion is pbrt-v3's well-known copper eta (0.2004, 0.9240, 1.1022)
//    and k (3.9129, 2.4528, 2.1422) (tested in spectrum_test.cpp).
//  * glass-BK7, glass-BAF10, glass-FK51A, glass-LASF9, glass-F5: index of
//    refraction from the Sellmeier equation with the Schott catalogue
//    coefficients, sampled every 5 nm from 300 to 900 nm. (Tested against the
//    catalogue n_d and Abbe numbers.)
//  * stdillum-D65: CIE D65 (5 nm, from the CIE table), scaled to luminance
//    Y = 1 as pbrt-v4 normalises its named illuminants.
//
// Other pbrt-v4 names (metal-Ag/Al/Au/CuZn/MgO/TiO2, the other glasses and
// illuminants, camera curves) are recognised and reported as "not available"
// instead of guessing values.
#include <cmath>
#include <string>

#include "spectrum/cie_data.h"
#include "spectrum/spectrum_conversion.h"

namespace lsc {
namespace {

const float kCopperLambda[56] = {
    298.7570554f, 302.4004341f, 306.1337728f, 309.960445f,  313.8839949f, 317.9081487f,
    322.036826f,  326.2741526f, 330.6244747f, 335.092373f,  339.6826795f, 344.4004944f,
    349.2512056f, 354.2405086f, 359.374429f,  364.6593471f, 370.1020239f, 375.7096303f,
    381.4897785f, 387.4505563f, 393.6005651f, 399.9489613f, 406.5055016f, 413.2805933f,
    420.2853492f, 427.5316483f, 435.0322035f, 442.8006357f, 450.8515564f, 459.2006593f,
    467.8648226f, 476.8622231f, 486.2124627f, 495.936712f,  506.0578694f, 516.6007417f,
    527.5922468f, 539.0616435f, 551.0407911f, 563.5644455f, 576.6705953f, 590.4008476f,
    604.8008683f, 619.92089f,   635.8162974f, 652.5483053f, 670.1847459f, 688.8009889f,
    708.4810171f, 729.3186941f, 751.4192606f, 775.9005897f, 801.1608634f, 828.0011054f,
    856.7058839f, 887.2847402f};
const float kCopperEta[56] = {
    1.400313f, 1.38f,     1.358438f, 1.34f,     1.329063f, 1.325f,    1.3325f,   1.34f,
    1.334375f, 1.325f,    1.317812f, 1.31f,     1.300313f, 1.29f,     1.281563f, 1.27f,
    1.249062f, 1.225f,    1.2f,      1.18f,     1.174375f, 1.175f,    1.1775f,   1.18f,
    1.178125f, 1.175f,    1.172812f, 1.17f,     1.165312f, 1.16f,     1.155312f, 1.15f,
    1.142812f, 1.135f,    1.131562f, 1.12f,     1.092437f, 1.04f,     0.950375f, 0.826f,
    0.645875f, 0.468f,    0.35125f,  0.272f,    0.230813f, 0.214f,    0.20925f,  0.213f,
    0.21625f,  0.223f,    0.2365f,   0.25f,     0.254188f, 0.26f,     0.28f,     0.3f};
const float kCopperK[56] = {
    1.662125f, 1.687f,    1.703313f, 1.72f,     1.744563f, 1.77f,     1.791625f, 1.81f,
    1.822125f, 1.834f,    1.85175f,  1.872f,    1.89425f,  1.916f,    1.931688f, 1.95f,
    1.972438f, 2.015f,    2.121562f, 2.21f,     2.177188f, 2.13f,     2.160063f, 2.21f,
    2.249938f, 2.289f,    2.326f,    2.362f,    2.397625f, 2.433f,    2.469187f, 2.504f,
    2.535875f, 2.564f,    2.589625f, 2.605f,    2.595562f, 2.583f,    2.5765f,   2.599f,
    2.678062f, 2.809f,    3.01075f,  3.24f,     3.458187f, 3.67f,     3.863125f, 4.05f,
    4.239563f, 4.43f,     4.619563f, 4.817f,    5.034125f, 5.26f,     5.485625f, 5.717f};

struct SellmeierGlass {
  const char *name;
  double B[3], C[3];  // C in um^2
};
const SellmeierGlass kGlasses[] = {
    {"glass-BK7", {1.03961212, 0.231792344, 1.01046945}, {0.00600069867, 0.0200179144, 103.560653}},
    {"glass-BAF10", {1.5851495, 0.143559385, 1.08521269}, {0.00926681282, 0.0424489805, 105.613573}},
    {"glass-FK51A", {0.971247817, 0.216901417, 0.904651666}, {0.00472301995, 0.0153575612, 168.68133}},
    {"glass-LASF9", {2.00029547, 0.298926886, 1.80691843}, {0.0121426017, 0.0538736236, 156.530829}},
    {"glass-F5", {1.3104463, 0.19603426, 0.96612977}, {0.00958633048, 0.0457627627, 115.011883}},
};

double SellmeierIndex(const SellmeierGlass &g, double lambdaNm) {
  double l2 = (lambdaNm * 1e-3) * (lambdaNm * 1e-3);
  double n2 = 1;
  for (int i = 0; i < 3; ++i) n2 += g.B[i] * l2 / (l2 - g.C[i]);
  return std::sqrt(n2);
}

// Names pbrt-v4 defines (src/pbrt/util/spectrum.cpp, namedSpectra).
const char *const kPbrtV4Names[] = {
    "glass-BK7", "glass-BAF10", "glass-FK51A", "glass-LASF9", "glass-F5", "glass-F10", "glass-F11",
    "metal-Ag-eta", "metal-Ag-k", "metal-Al-eta", "metal-Al-k", "metal-Au-eta", "metal-Au-k",
    "metal-Cu-eta", "metal-Cu-k", "metal-CuZn-eta", "metal-CuZn-k", "metal-MgO-eta", "metal-MgO-k",
    "metal-TiO2-eta", "metal-TiO2-k", "stdillum-A", "stdillum-D50", "stdillum-D65", "stdillum-F1",
    "stdillum-F2", "stdillum-F3", "stdillum-F4", "stdillum-F5", "stdillum-F6", "stdillum-F7",
    "stdillum-F8", "stdillum-F9", "stdillum-F10", "stdillum-F11", "stdillum-F12", "illum-acesD60",
    "illum-shortwhite", "illum-longwhite", "illum-LED-B1", "illum-LED-B2", "illum-LED-B3",
    "illum-LED-B4", "illum-LED-B5", "illum-LED-BH1", "illum-LED-RGB1", "illum-LED-V1",
    "illum-LED-V2", "canon_eos_100d_r", "canon_eos_100d_g", "canon_eos_100d_b"};

}  // namespace

bool IsPbrtV4SpectrumName(std::string_view name) {
  for (const char *n : kPbrtV4Names)
    if (name == n) return true;
  // Camera response curves and LED/fluorescent families follow fixed prefixes.
  return name.rfind("canon_", 0) == 0 || name.rfind("nikon_", 0) == 0 ||
         name.rfind("sony_", 0) == 0 || name.rfind("hasselblad_", 0) == 0 ||
         name.rfind("fujifilm_", 0) == 0 || name.rfind("stdillum-", 0) == 0 ||
         name.rfind("illum-", 0) == 0;
}

bool GetNamedSpectrum(std::string_view name, std::vector<float> *lambda, std::vector<float> *values) {
  lambda->clear();
  values->clear();
  if (name == "metal-Cu-eta" || name == "metal-Cu-k") {
    const float *v = name == "metal-Cu-eta" ? kCopperEta : kCopperK;
    lambda->assign(kCopperLambda, kCopperLambda + 56);
    values->assign(v, v + 56);
    return true;
  }
  for (const SellmeierGlass &g : kGlasses)
    if (name == g.name) {
      for (int l = 300; l <= 900; l += 5) {
        lambda->push_back(float(l));
        values->push_back(float(SellmeierIndex(g, l)));
      }
      return true;
    }
  if (name == "stdillum-D65") {
    for (int i = 0; i < kCieD65Count; ++i) {
      lambda->push_back(kCieD65FirstLambda + kCieD65Step * float(i));
      values->push_back(kCieD65[i]);
    }
    float xyz[3];
    SampledToXYZ(lambda->data(), values->data(), int(lambda->size()), xyz);
    for (float &v : *values) v /= xyz[1];
    return true;
  }
  return false;
}

std::vector<std::string> AvailableNamedSpectra() {
  std::vector<std::string> names = {"metal-Cu-eta", "metal-Cu-k", "stdillum-D65"};
  for (const SellmeierGlass &g : kGlasses) names.push_back(g.name);
  return names;
}

}  // namespace lsc
