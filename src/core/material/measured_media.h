// Measured scattering coefficients of real media (mm^-1) by name, as in
// pbrt-v3's GetMediumScatteringProperties: Jensen et al. 2001 ("Apple",
// "Ketchup", "Skin1", ...) and Narasimhan et al. 2006 ("Espresso",
// "Regular Milk", ...). sigma_prime_s is the REDUCED scattering coefficient.
// Used by the subsurface material (and by named media, "string preset").
#pragma once
#include <string>

#include "spectrum/spectrum.h"

namespace lsc {

bool GetMediumScatteringProperties(const std::string &name, Spectrum *sigma_a, Spectrum *sigma_prime_s);

}  // namespace lsc
