// HomogeneousMedium: constant sigma_a, sigma_s and HG asymmetry g.
// Transmittance is Beer-Lambert exp(-sigma_t d); distances are sampled
// exponentially in one colour channel chosen uniformly, the pdf being the
// average over channels (single-sample MIS over the three channels, so
// chromatic media stay unbiased).
#include <cmath>
#include <limits>

#include "medium/medium.h"
#include "sampler/sampler.h"

namespace lsc {
namespace {

class HomogeneousMedium : public Medium {
 public:
  HomogeneousMedium(const Spectrum &sigma_a, const Spectrum &sigma_s, float g)
      : sigma_s_(sigma_s), sigma_t_(sigma_a + sigma_s), phase_(g) {}

  Spectrum Tr(const Ray &ray, Sampler &) const override {
    return Exp(-sigma_t_ * PathLength(ray, ray.tMax));
  }

  Spectrum Sample(const Ray &ray, Sampler &sampler, MediumInteraction *mi) const override {
    int channel = std::min(int(sampler.Get1D() * 3), 2);
    float st = sigma_t_[channel];
    float len = Length(ray.d);
    // Distance in world units; infinite when the channel does not attenuate.
    float dist = st > 0 ? -std::log(1 - sampler.Get1D()) / st : INFINITY;
    float t = std::min(dist / len, ray.tMax);
    bool sampled = t < ray.tMax;
    if (sampled) mi->Set(ray(t), -ray.d, ray.time, this, &phase_);
    Spectrum Tr = Exp(-sigma_t_ * PathLength(ray, t));
    Spectrum density = sampled ? sigma_t_ * Tr : Tr;
    float pdf = density.Average();
    if (pdf == 0) return Spectrum(0.f);  // only for sigma_t = inf-like underflow
    return sampled ? Tr * sigma_s_ / pdf : Tr / pdf;
  }

 private:
  // World distance of the ray's first t, clamped so 0 * inf never appears.
  static float PathLength(const Ray &ray, float t) {
    return std::min(t * Length(ray.d), std::numeric_limits<float>::max());
  }
  Spectrum sigma_s_, sigma_t_;
  HenyeyGreenstein phase_;
};

std::shared_ptr<Medium> CreateHomogeneous(const MediumEntity &m, const TextureParams &tp) {
  Spectrum sig_a, sig_s;
  float g;
  if (!ReadMediumCoefficients(m, tp, &sig_a, &sig_s, &g)) return nullptr;
  return std::make_shared<HomogeneousMedium>(sig_a, sig_s, g);
}

LSC_REGISTER_PLUGIN(MediumRegistry, "homogeneous", CreateHomogeneous);

}  // namespace

}  // namespace lsc
