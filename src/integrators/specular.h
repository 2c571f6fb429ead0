// Perfect specular reflection/transmission recursion with ray differentials
// (pbrt-v3's SamplerIntegrator::SpecularReflect/SpecularTransmit), shared by
// the whitted and directlighting integrators. `li` is called with the child
// ray and the throughput to apply to everything it adds.
#pragma once
#include "integrator/integrator.h"

namespace lsc {

template <typename LiFn>
void SpecularBounce(const RayDifferential &ray, const SurfaceInteraction &isect, Sampler &sampler, bool transmit,
                    const Spectrum &beta, LiFn &&li) {
  Vec3f wo = isect.wo, wi;
  float pdf;
  uint8_t type = uint8_t((transmit ? BSDF_TRANSMISSION : BSDF_REFLECTION) | BSDF_SPECULAR);
  // Without such a lobe Sample_f returns nothing whatever u is: only its
  // sample dimensions are consumed.
  if (isect.bsdf->NumComponents(type) == 0) {
    sampler.Skip2D();
    return;
  }
  Spectrum f = isect.bsdf->Sample_f(wo, &wi, sampler.Get2D(), &pdf, type);
  Vec3f ns = isect.shading.n;
  if (!(pdf > 0 && !f.IsBlack() && AbsDot(wi, ns) != 0)) return;
  RayDifferential rd(isect.SpawnRay(wi));
  if (ray.hasDifferentials) {
    rd.hasDifferentials = true;
    rd.rxOrigin = isect.p + isect.dpdx;
    rd.ryOrigin = isect.p + isect.dpdy;
    Vec3f dndx = isect.shading.dndu * isect.dudx + isect.shading.dndv * isect.dvdx;
    Vec3f dndy = isect.shading.dndu * isect.dudy + isect.shading.dndv * isect.dvdy;
    Vec3f dwodx = -ray.rxDirection - wo, dwody = -ray.ryDirection - wo;
    if (!transmit) {
      float dDNdx = Dot(dwodx, ns) + Dot(wo, dndx), dDNdy = Dot(dwody, ns) + Dot(wo, dndy);
      rd.rxDirection = wi - dwodx + 2.f * (Dot(wo, ns) * dndx + dDNdx * ns);
      rd.ryDirection = wi - dwody + 2.f * (Dot(wo, ns) * dndy + dDNdy * ns);
    } else {
      float eta = 1 / isect.bsdf->eta;
      if (Dot(wo, ns) < 0) {
        eta = 1 / eta;
        ns = -ns;
        dndx = -dndx;
        dndy = -dndy;
      }
      float dDNdx = Dot(dwodx, ns) + Dot(wo, dndx), dDNdy = Dot(dwody, ns) + Dot(wo, dndy);
      float mu = eta * Dot(wo, ns) - AbsDot(wi, ns);
      float dmudx = (eta - (eta * eta * Dot(wo, ns)) / AbsDot(wi, ns)) * dDNdx;
      float dmudy = (eta - (eta * eta * Dot(wo, ns)) / AbsDot(wi, ns)) * dDNdy;
      rd.rxDirection = wi - eta * dwodx + (mu * dndx + dmudx * ns);
      rd.ryDirection = wi - eta * dwody + (mu * dndy + dmudy * ns);
    }
  }
  li(rd, beta * f * (AbsDot(wi, ns) / pdf));
}

}  // namespace lsc
