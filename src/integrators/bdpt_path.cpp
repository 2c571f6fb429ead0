// BDPT vertices, subpaths, connections and MIS weights (see bdpt.h).
#include "integrators/bdpt.h"

#include <optional>

#include "material/bxdf.h"

namespace lsc::bdpt {

// ---------------------------------------------------------------- light sampling

LightSampling::LightSampling(const Scene &scene, bool byPower) {
  std::vector<float> w(scene.lights.size(), 1.f);
  if (byPower)
    for (size_t i = 0; i < w.size(); ++i) w[i] = std::max(0.f, scene.lights[i]->Power().Luminance());
  if (!w.empty()) distrib = Distribution1D(w.data(), int(w.size()));
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    lights.push_back(scene.lights[i].get());
    pmf.push_back(distrib.DiscretePDF(int(i)));
  }
  auto opaque = [](const std::vector<GeometryRecord> &geoms) {
    for (const GeometryRecord &g : geoms)
      if (g.kind != GeometryRecord::Kind::Instance && !g.material) return false;
    return true;
  };
  occlusionOnly = scene.media.empty() && !scene.cameraMedium && opaque(scene.rootGeoms);
  for (const ObjectScene &o : scene.objects) occlusionOnly = occlusionOnly && opaque(o.geoms);
}

// Transmittance(scene, p0, p1, sampler), by a shadow ray where it can only
// be 0 or 1 (LightSampling::occlusionOnly; no medium consumes samples then).
static Spectrum Tr(const Scene &scene, const LightSampling &ls, const Interaction &p0, const Interaction &p1,
                   Sampler &sampler) {
  if (ls.occlusionOnly) return scene.IntersectP(p0.SpawnRayTo(p1)) ? Spectrum(0.f) : Spectrum(1.f);
  return Transmittance(scene, p0, p1, sampler);
}

float LightSampling::PdfBySearch(const Light *light) const {
  for (size_t i = 0; i < lights.size(); ++i)
    if (lights[i] == light) return pmf[i];
  return 0.f;
}

// Density of an escaped/infinite light vertex in direction w (towards the
// scene), summed over the infinite lights weighted by their selection pdf.
static float InfiniteLightDensity(const Scene &scene, const LightSampling &ls, const Vec3f &w) {
  float pdf = 0;
  for (const Light *light : scene.infiniteLights) pdf += light->Pdf_Li(Interaction(), -w, nullptr) * ls.Pdf(light);
  return pdf;
}

// ---------------------------------------------------------------- vertices

Vertex Vertex::MakeCamera(const lsc::Camera *c, const Ray &ray, const Spectrum &beta) {
  Vertex v;
  v.type = VertexType::Camera;
  v.camera = c;
  v.beta = beta;
  v.si.p = ray.o;
  v.si.time = ray.time;
  return v;
}

Vertex Vertex::MakeCamera(const lsc::Camera *c, const Interaction &it, const Spectrum &beta) {
  Vertex v;
  v.InitCamera(c, it, beta);
  return v;
}

void Vertex::InitCamera(const lsc::Camera *c, const Interaction &it, const Spectrum &beta_) {
  type = VertexType::Camera;
  camera = c;
  beta = beta_;
  static_cast<Interaction &>(si) = it;
}

Vertex Vertex::MakeLight(const lsc::Light *l, const Ray &ray, const Vec3f &nLight, const Spectrum &Le, float pdf) {
  Vertex v;
  v.type = VertexType::Light;
  v.light = l;
  v.beta = Le;
  v.pdfFwd = pdf;
  v.si.p = ray.o;
  v.si.time = ray.time;
  v.si.n = nLight;
  return v;
}

Vertex Vertex::MakeLight(const lsc::Light *l, const Interaction &it, const Spectrum &beta, float pdf) {
  Vertex v;
  v.InitLight(l, it, beta, pdf);
  return v;
}

void Vertex::InitLight(const lsc::Light *l, const Interaction &it, const Spectrum &beta_, float pdf) {
  type = VertexType::Light;
  light = l;
  beta = beta_;
  pdfFwd = pdf;
  static_cast<Interaction &>(si) = it;
}

Vertex Vertex::MakeEscaped(const Ray &ray, const Spectrum &beta, float pdf) {
  // pbrt-v3's EndpointInteraction(ray): a point one unit along the ray, facing back.
  Vertex v;
  v.type = VertexType::Light;
  v.beta = beta;
  v.pdfFwd = pdf;
  v.si.p = ray(1);
  v.si.time = ray.time;
  v.si.n = -ray.d;
  return v;
}

Vertex Vertex::MakeMedium(const MediumInteraction &mi, const Spectrum &beta, float pdf, const Vertex &prev) {
  Vertex v;
  v.type = VertexType::Medium;
  v.beta = beta;
  v.phase = mi.phase;
  static_cast<Interaction &>(v.si) = mi;
  v.pdfFwd = prev.ConvertDensity(pdf, v);
  return v;
}

Vertex Vertex::MakeSurface(const SurfaceInteraction &si, const Spectrum &beta, float pdf, const Vertex &prev) {
  Vertex v;
  v.si = si;
  v.SetSurface(beta, pdf, prev);
  return v;
}

void Vertex::SetSurface(const Spectrum &beta_, float pdf, const Vertex &prev) {
  type = VertexType::Surface;
  delta = false;
  beta = beta_;
  pdfRev = 0;
  camera = nullptr;
  light = nullptr;
  phase = nullptr;
  pdfFwd = prev.ConvertDensity(pdf, *this);
}

bool Vertex::IsConnectible() const {
  switch (type) {
    case VertexType::Light: return !light || (light->flags & LIGHT_DELTA_DIRECTION) == 0;
    case VertexType::Camera: return true;
    case VertexType::Medium: return true;
    case VertexType::Surface:
      return si.bsdf && si.bsdf->NumComponents(uint8_t(BSDF_DIFFUSE | BSDF_GLOSSY | BSDF_REFLECTION |
                                                        BSDF_TRANSMISSION)) > 0;
  }
  return false;
}

float CorrectShadingNormal(const SurfaceInteraction &si, const Vec3f &wo, const Vec3f &wi, TransportMode mode) {
  // Adjoint BSDF with shading normals (Veach 1997, sec. 5.3): light paths
  // need the ratio of shading to geometric cosines.
  if (mode != TransportMode::Importance) return 1;
  float num = AbsDot(wo, si.shading.n) * AbsDot(wi, si.n);
  float denom = AbsDot(wo, si.n) * AbsDot(wi, si.shading.n);
  return denom == 0 ? 0 : num / denom;
}

Spectrum Vertex::f(const Vertex &next, TransportMode mode) const {
  Vec3f wi = next.p() - p();
  if (LengthSquared(wi) == 0) return Spectrum(0.f);
  wi = Normalize(wi);
  if (type == VertexType::Medium) return phase ? Spectrum(phase->p(si.wo, wi)) : Spectrum(0.f);
  if (type != VertexType::Surface || !si.bsdf) return Spectrum(0.f);
  return si.bsdf->f(si.wo, wi) * CorrectShadingNormal(si, si.wo, wi, mode);
}

float Vertex::ConvertDensity(float pdf, const Vertex &next) const {
  if (next.IsInfiniteLight()) return pdf;  // infinite lights: densities stay per solid angle
  Vec3f w = next.p() - p();
  float d2 = LengthSquared(w);
  if (d2 == 0) return 0;
  float invDist2 = 1 / d2;
  if (next.IsOnSurface()) pdf *= AbsDot(next.ng(), w * std::sqrt(invDist2));
  return pdf * invDist2;
}

float Vertex::Pdf(const Scene &scene, const Vertex *prev, const Vertex &next) const {
  if (type == VertexType::Light) return PdfLight(scene, next);
  Vec3f wn = next.p() - p();
  if (LengthSquared(wn) == 0) return 0;
  wn = Normalize(wn);
  Vec3f wp;
  if (prev) {
    wp = prev->p() - p();
    if (LengthSquared(wp) == 0) return 0;
    wp = Normalize(wp);
  }
  float pdf = 0, unused;
  if (type == VertexType::Camera) camera->Pdf_We(Ray(p(), wn, INFINITY, time()), &unused, &pdf);
  else if (type == VertexType::Medium) pdf = phase ? phase->p(wp, wn) : 0.f;
  else if (si.bsdf) pdf = si.bsdf->Pdf(wp, wn);
  return ConvertDensity(pdf, next);
}

float Vertex::PdfLight(const Scene &scene, const Vertex &v) const {
  Vec3f w = v.p() - p();
  float d2 = LengthSquared(w);
  if (d2 == 0) return 0;
  float invDist2 = 1 / d2;
  w = w * std::sqrt(invDist2);
  float pdf;
  if (IsInfiniteLight()) {
    // Rays of infinite lights start on a disk of the scene's radius.
    Vec3f c;
    float r;
    scene.WorldBound(&c, &r);
    pdf = r > 0 ? 1 / (Pi * r * r) : 0;
  } else {
    const lsc::Light *l = Emitter();
    if (!l) return 0;
    float pdfPos, pdfDir;
    l->Pdf_Le(Ray(p(), w, INFINITY, time()), ng(), &pdfPos, &pdfDir);
    pdf = pdfDir * invDist2;
  }
  if (v.IsOnSurface()) pdf *= AbsDot(v.ng(), w);
  return pdf;
}

float Vertex::PdfLightOrigin(const Scene &scene, const Vertex &v, const LightSampling &ls) const {
  Vec3f w = v.p() - p();
  if (LengthSquared(w) == 0) return 0;
  w = Normalize(w);
  if (IsInfiniteLight()) return InfiniteLightDensity(scene, ls, w);
  const lsc::Light *l = Emitter();
  if (!l) return 0;
  float pdfPos, pdfDir;
  l->Pdf_Le(Ray(p(), w, INFINITY, time()), ng(), &pdfPos, &pdfDir);
  return pdfPos * ls.Pdf(l);
}

void Vertex::Le(const Scene &scene, const Vertex &v, const Spectrum &scale, GroupRadiance *out) const {
  if (!IsLight()) return;
  Vec3f w = v.p() - p();
  if (LengthSquared(w) == 0) return;
  w = Normalize(w);
  if (IsInfiniteLight()) {
    RayDifferential r(Ray(p(), -w));
    for (const lsc::Light *l : scene.infiniteLights) out->Add(l->group, l->Le(r) * scale);
  } else if (si.areaLight) {
    out->Add(si.areaLight->group, si.areaLight->L(si, w) * scale);
  }
}

// ---------------------------------------------------------------- subpaths

// pbrt-v3's RandomWalk: extends path[0..] (path[-1] is the endpoint).
static int RandomWalk(const Scene &scene, RayDifferential ray, Sampler &sampler, MemoryArena &arena, Spectrum beta,
                      float pdf, int maxDepth, TransportMode mode, Vertex *path) {
  if (maxDepth == 0) return 0;
  int bounces = 0;
  float pdfFwd = pdf, pdfRev = 0;
  // Interface crossings are not bounces; bound them so that coincident
  // interface surfaces cannot hang the walk.
  int interfaceCrossings = 0;
  while (true) {
    // The hit is found straight into the vertex it becomes (SetSurface).
    Vertex &vertex = path[bounces], &prev = path[bounces - 1];
    SurfaceInteraction &isect = vertex.si;
    bool found = scene.Intersect(ray, &isect);
    MediumInteraction mi;
    if (ray.medium) {
      Ray seg = ray;
      if (found) seg.tMax = Length(isect.p - ray.o) / Length(ray.d);
      beta *= ray.medium->Sample(seg, sampler, &mi);
    }
    if (beta.IsBlack()) break;
    if (mi.IsValid()) {
      vertex = Vertex::MakeMedium(mi, beta, pdfFwd, prev);
      if (++bounces >= maxDepth) break;
      Vec3f wi;
      pdfFwd = pdfRev = mi.phase->Sample_p(-ray.d, &wi, sampler.Get2D());
      ray = RayDifferential(mi.SpawnRay(wi));
    } else {
      if (!found) {
        // Escaped camera rays become (infinite) light vertices.
        if (mode == TransportMode::Radiance) {
          vertex = Vertex::MakeEscaped(ray, beta, pdfFwd);
          ++bounces;
        }
        break;
      }
      ComputeScatteringFunctions(&isect, ray, arena, true, mode);
      if (!isect.bsdf) {  // medium interface: pass through
        if (++interfaceCrossings > 1024) break;
        ray = RayDifferential(isect.SpawnRay(ray.d));
        continue;
      }
      vertex.SetSurface(beta, pdfFwd, prev);
      if (++bounces >= maxDepth) break;
      Vec3f wi, wo = isect.wo;
      uint8_t type = 0;
      Spectrum f = isect.bsdf->Sample_f(wo, &wi, sampler.Get2D(), &pdfFwd, BSDF_ALL, &type);
      if (f.IsBlack() || pdfFwd == 0.f) break;
      beta *= f * AbsDot(wi, isect.shading.n) / pdfFwd;
      pdfRev = isect.bsdf->Pdf(wi, wo, BSDF_ALL);
      if (type & BSDF_SPECULAR) {
        vertex.delta = true;
        pdfRev = pdfFwd = 0;
      }
      beta *= CorrectShadingNormal(isect, wo, wi, mode);
      ray = RayDifferential(isect.SpawnRay(wi));
    }
    prev.pdfRev = vertex.ConvertDensity(pdfRev, prev);
  }
  return bounces;
}

int GenerateCameraSubpath(const Scene &scene, Sampler &sampler, MemoryArena &arena, int maxDepth,
                          const lsc::Camera &camera, Vec2f pFilm, float raySpread, Vertex *path) {
  if (maxDepth == 0) return 0;
  CameraSample cs;
  cs.pFilm = pFilm;
  cs.time = sampler.Get1D();
  if (camera.UsesLensSample()) cs.pLens = sampler.Get2D();
  else sampler.Skip2D();  // a pinhole: the same dimensions, not computed (as the render driver)
  RayDifferential ray;
  float w = camera.GenerateRayDifferential(cs, &ray);
  BlameCameraRay();
  Spectrum beta(w);
  ray.ScaleDifferentials(raySpread);
  ray.medium = scene.cameraMedium;
  path[0] = Vertex::MakeCamera(&camera, ray, beta);
  path[0].si.mediumInside = path[0].si.mediumOutside = scene.cameraMedium;
  path[0].delta = !camera.SupportsImportance();
  float pdfPos, pdfDir;
  camera.Pdf_We(ray, &pdfPos, &pdfDir);
  return RandomWalk(scene, ray, sampler, arena, beta, pdfDir, maxDepth - 1, TransportMode::Radiance, path + 1) + 1;
}

int GenerateLightSubpath(const Scene &scene, Sampler &sampler, MemoryArena &arena, int maxDepth, float time,
                         const LightSampling &ls, Vertex *path) {
  if (maxDepth == 0 || !ls.Valid()) return 0;
  float lightPdf;
  int lightNum = ls.distrib.SampleDiscrete(sampler.Get1D(), &lightPdf);
  if (lightPdf == 0) return 0;
  const Light *light = scene.lights[size_t(lightNum)].get();
  Ray ray;
  Vec3f nLight;
  float pdfPos, pdfDir;
  Vec2f u1 = sampler.Get2D();
  Vec2f u2 = sampler.Get2D();
  Spectrum Le = light->Sample_Le(u1, u2, time, &ray, &nLight, &pdfPos, &pdfDir);
  BlameEmittedRay(light->descIndex);
  if (pdfPos == 0 || pdfDir == 0 || Le.IsBlack()) return 0;
  // Rays leave finite lights in the light's medium (pbrt-v3: rays of
  // infinite and distant lights start in vacuum).
  if (!(light->flags & (LIGHT_INFINITE | LIGHT_DELTA_DIRECTION))) ray.medium = light->medium;
  path[0] = Vertex::MakeLight(light, ray, nLight, Le, pdfPos * lightPdf);
  path[0].si.mediumInside = path[0].si.mediumOutside = ray.medium;
  Spectrum beta = Le * (AbsDot(nLight, ray.d) / (lightPdf * pdfPos * pdfDir));
  int nVertices =
      RandomWalk(scene, RayDifferential(ray), sampler, arena, beta, pdfDir, maxDepth - 1, TransportMode::Importance,
                 path + 1);
  // Infinite lights: the first surface vertex's density is the disk density
  // projected, and the light vertex's is the directional one.
  if (path[0].IsInfiniteLight()) {
    if (nVertices > 0) {
      path[1].pdfFwd = pdfPos;
      if (path[1].IsOnSurface()) path[1].pdfFwd *= AbsDot(ray.d, path[1].ng());
    }
    path[0].pdfFwd = InfiniteLightDensity(scene, ls, ray.d);
  }
  return nVertices + 1;
}

// ---------------------------------------------------------------- connections

static Spectrum G(const Scene &scene, const LightSampling &ls, Sampler &sampler, const Vertex &v0, const Vertex &v1) {
  Vec3f d = v0.p() - v1.p();
  float g = 1 / LengthSquared(d);
  d = d * std::sqrt(g);
  if (v0.IsOnSurface()) g *= AbsDot(v0.ns(), d);
  if (v1.IsOnSurface()) g *= AbsDot(v1.ns(), d);
  return Tr(scene, ls, v0.It(), v1.It(), sampler) * g;
}

// MIS weight of strategy (s, t) among all strategies that could have
// produced the same path: 1 / (1 + sum_i r_i) with r_i = p_i / p_s (balance
// heuristic, what pbrt-v3's code does) or (p_i / p_s)^2 (power heuristic,
// exponent 2). The ratios are built up vertex by vertex from forward and
// reverse area densities (pbrt-v3); zero densities of delta vertices are
// remapped to 1 and strategies that cannot sample a delta vertex skipped.
//
// pbrt-v3's MISWeight overwrites the subpaths in place for the duration of
// the call (ScopedAssignment: the sampled vertex over the subpath's
// endpoint, delta = false at the two connection vertices, four reverse
// densities); that copies whole vertices (~300 bytes) in and out for every
// s = 1 and t = 1 strategy. Here the subpaths stay untouched and the walk
// reads those overrides instead: the same values in the same order, so the
// same weight bit for bit. (The densities never read delta or pdfRev.)
static float MISWeight(const Scene &scene, const Vertex *lightVertices, const Vertex *cameraVertices,
                       const Vertex *sampled, int s, int t, const LightSampling &ls, bool power) {
  if (s + t == 2) return 1;
  auto remap0 = [](float f) { return f != 0 ? f : 1.f; };
  // The vertex sampled by the connection replaces the subpath's endpoint.
  const Vertex *qs = s > 0 ? (s == 1 && sampled ? sampled : &lightVertices[s - 1]) : nullptr,
               *pt = t > 0 ? (t == 1 && sampled ? sampled : &cameraVertices[t - 1]) : nullptr,
               *qsMinus = s > 1 ? &lightVertices[s - 2] : nullptr, *ptMinus = t > 1 ? &cameraVertices[t - 2] : nullptr;

  // Reverse densities at the connection vertices and their predecessors.
  float ptRev = 0, ptMinusRev = 0, qsRev = 0, qsMinusRev = 0;
  if (pt) ptRev = s > 0 ? qs->Pdf(scene, qsMinus, *pt) : pt->PdfLightOrigin(scene, *ptMinus, ls);
  if (ptMinus) ptMinusRev = s > 0 ? pt->Pdf(scene, qs, *ptMinus) : pt->PdfLight(scene, *ptMinus);
  if (qs) qsRev = pt->Pdf(scene, ptMinus, *qs);
  if (qsMinus) qsMinusRev = qs->Pdf(scene, pt, *qsMinus);

  // Camera subpath: vertex i's (pdfRev, pdfFwd, delta), with the overrides
  // at t - 1 (connection vertex: never degenerate) and t - 2 (vertex i - 1
  // is never the connection vertex).
  float sumRi = 0, ri = 1;
  for (int i = t - 1; i > 0; --i) {
    const Vertex &v = i == t - 1 ? *pt : cameraVertices[i];
    float rev = i == t - 1 ? ptRev : (i == t - 2 ? ptMinusRev : v.pdfRev);
    bool delta = i == t - 1 ? false : v.delta;
    ri *= remap0(rev) / remap0(v.pdfFwd);
    if (!delta && !cameraVertices[i - 1].delta) sumRi += power ? ri * ri : ri;
  }
  // Light subpath, the same way (vertex 0: a delta light cannot be hit).
  ri = 1;
  for (int i = s - 1; i >= 0; --i) {
    const Vertex &v = i == s - 1 ? *qs : lightVertices[i];
    float rev = i == s - 1 ? qsRev : (i == s - 2 ? qsMinusRev : v.pdfRev);
    bool delta = i == s - 1 ? false : v.delta;
    bool deltaLightVertex = i > 0 ? lightVertices[i - 1].delta : (s == 1 ? *qs : lightVertices[0]).IsDeltaLight();
    ri *= remap0(rev) / remap0(v.pdfFwd);
    if (!delta && !deltaLightVertex) sumRi += power ? ri * ri : ri;
  }
  return 1 / (1 + sumRi);
}

Spectrum ConnectBDPT(const Scene &scene, Vertex *lightVertices, Vertex *cameraVertices, int s, int t,
                     const LightSampling &ls, const lsc::Camera &camera, const Bounds2i &rasterBounds,
                     Sampler &sampler, Vec2f *pRaster, GroupRadiance *out, float *misWeightOut, bool power) {
  if (misWeightOut) *misWeightOut = 0;
  // Escaped camera rays only make s = 0 paths.
  if (t > 1 && s != 0 && cameraVertices[t - 1].type == VertexType::Light) return Spectrum(0.f);

  Spectrum L(0.f);
  std::optional<Vertex> sampled;  // t = 1 / s = 1: the endpoint the connection sampled
  int group = -1;
  GroupRadiance emitted;  // s = 0: by group, unweighted
  if (s == 0) {
    const Vertex &pt = cameraVertices[t - 1];
    if (pt.IsLight()) {
      pt.Le(scene, cameraVertices[t - 2], pt.beta, &emitted);
      L = emitted.Total();
    }
  } else if (t == 1) {
    const Vertex &qs = lightVertices[s - 1];
    if (qs.IsConnectible() && camera.SupportsImportance()) {
      Interaction lens;
      Vec3f wi;
      float pdf;
      Vec2f pr;
      Spectrum Wi = camera.Sample_Wi(qs.It(), sampler.Get2D(), &wi, &pdf, &pr, &lens);
      bool onFilm = pr.x >= float(rasterBounds.pMin.x) && pr.x < float(rasterBounds.pMax.x) &&
                    pr.y >= float(rasterBounds.pMin.y) && pr.y < float(rasterBounds.pMax.y);
      if (pdf > 0 && !Wi.IsBlack() && onFilm) {
        *pRaster = pr;
        sampled.emplace().InitCamera(&camera, lens, Wi / pdf);
        L = qs.beta * qs.f(*sampled, TransportMode::Importance) * sampled->beta;
        if (qs.IsOnSurface()) L *= AbsDot(wi, qs.ns());
        lens.mediumInside = lens.mediumOutside = scene.cameraMedium;
        if (!L.IsBlack()) L *= Tr(scene, ls, qs.It(), lens, sampler);
        group = lightVertices[0].light ? lightVertices[0].light->group : -1;
      }
    }
  } else if (s == 1) {
    const Vertex &pt = cameraVertices[t - 1];
    if (pt.IsConnectible() && ls.Valid()) {
      float lightPdf;
      int lightNum = ls.distrib.SampleDiscrete(sampler.Get1D(), &lightPdf);
      const Light &light = *scene.lights[size_t(lightNum)];
      VisibilityTester vis;
      Vec3f wi;
      float pdf = 0;
      Spectrum lightWeight = light.Sample_Li(pt.It(), sampler.Get2D(), &wi, &pdf, &vis);
      BlameSampledLight(light.descIndex);
      if (pdf > 0 && lightPdf > 0 && !lightWeight.IsBlack()) {
        sampled.emplace().InitLight(&light, vis.p1, lightWeight / (pdf * lightPdf), 0);
        sampled->pdfFwd = sampled->PdfLightOrigin(scene, pt, ls);
        L = pt.beta * pt.f(*sampled, TransportMode::Radiance) * sampled->beta;
        if (pt.IsOnSurface()) L *= AbsDot(wi, pt.ns());
        if (!L.IsBlack()) L *= Tr(scene, ls, vis.p0, vis.p1, sampler);
        group = light.group;
      }
    }
  } else {
    const Vertex &qs = lightVertices[s - 1], &pt = cameraVertices[t - 1];
    if (qs.IsConnectible() && pt.IsConnectible()) {
      L = qs.beta * qs.f(pt, TransportMode::Importance) * pt.f(qs, TransportMode::Radiance) * pt.beta;
      if (!L.IsBlack()) L *= G(scene, ls, sampler, qs, pt);
      group = lightVertices[0].light ? lightVertices[0].light->group : -1;
    }
  }
  if (L.IsBlack()) return Spectrum(0.f);
  float w = MISWeight(scene, lightVertices, cameraVertices, sampled ? &*sampled : nullptr, s, t, ls, power);
  if (misWeightOut) *misWeightOut = w;
  L *= w;
  if (s == 0) {
    for (auto &e : emitted.entries) out->Add(e.group, e.L * w);
  } else if (group >= 0) {
    out->Add(group, L);
  }
  return L;
}

}  // namespace lsc::bdpt
