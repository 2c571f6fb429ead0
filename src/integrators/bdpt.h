// Bidirectional path tracing building blocks (pbrt-v3's bdpt.h/bdpt.cpp
// semantics), shared by the "bdpt" and "mlt" integrators: path vertices,
// camera and light subpath generation, the (s, t) connection with its
// multiple-importance weight (power heuristic, evaluated with pbrt-v3's
// ratio-of-densities recursion), and light-group attribution of every
// connection.
//
// Participating media (pbrt-v3's BDPT): subpaths scatter in media (medium
// vertices with the Henyey-Greenstein phase function) and every connection
// is weighted by the transmittance between its two vertices.
//
// Light groups: a connected path has exactly one emitting vertex, and its
// contribution goes to that emitter's group:
//   s >= 2, or s >= 1 with t = 1: the light that started the light subpath;
//   s = 1 (t >= 2):  the light sampled for the connection (pbrt-v3 replaces
//                    the light subpath's first vertex by a fresh Sample_Li
//                    sample, so that is the path's emitter);
//   s = 0:           the area light the camera subpath hit, or, for an
//                    escaped ray, each infinite light its own share Le_i.
// The MIS weight is a property of the path, not of the light, so splitting
// by group keeps sum(groups) == the pbrt-v3 estimate exactly.
#pragma once
#include <vector>

#include "integrator/integrator.h"
#include "medium/medium.h"

namespace lsc::bdpt {

// Light selection for light subpaths and s = 1 connections.
struct LightSampling {
  Distribution1D distrib;             // over scene.lights
  std::vector<const Light *> lights;  // scene.lights, to check Light::sceneIndex
  std::vector<float> pmf;             // distrib.DiscretePDF of each
  // Builds the "power" (default) or "uniform" distribution.
  LightSampling(const Scene &scene, bool byPower);
  // The choice probability of `light` (0 for a light not in scene.lights):
  // an index lookup through Light::sceneIndex (this is on every MIS weight).
  float Pdf(const Light *light) const {
    size_t i = size_t(light->sceneIndex);
    if (light->sceneIndex >= 0 && i < lights.size() && lights[i] == light) return pmf[i];
    return PdfBySearch(light);
  }
  float PdfBySearch(const Light *light) const;  // for a light whose sceneIndex is not its place
  bool Valid() const { return distrib.Count() > 0 && distrib.funcInt > 0; }
  // No media and no interface (material-less) surfaces: the transmittance
  // between two points is 1 or 0, an any-hit shadow ray (Transmittance
  // traces closest hits and builds each hit's interaction to find
  // interfaces to pass through). Set from the scene by the constructor.
  bool occlusionOnly = false;
};

enum class VertexType : uint8_t { Camera, Light, Surface, Medium };

struct Vertex {
  VertexType type = VertexType::Camera;
  bool delta = false;
  Spectrum beta{0.f};
  float pdfFwd = 0, pdfRev = 0;
  const Camera *camera = nullptr;
  const Light *light = nullptr;  // Light vertices; nullptr = an escaped camera ray
  const HenyeyGreenstein *phase = nullptr;  // Medium vertices
  // Surfaces: the full interaction (with BSDF). Medium vertices and
  // endpoints: the Interaction part only (p, n, wo, time, media; n = 0 for
  // points that are not on a surface, as pbrt-v3's EndpointInteraction).
  SurfaceInteraction si;

  static Vertex MakeCamera(const lsc::Camera *c, const Ray &ray, const Spectrum &beta);
  static Vertex MakeCamera(const lsc::Camera *c, const Interaction &it, const Spectrum &beta);
  static Vertex MakeLight(const lsc::Light *l, const Ray &ray, const Vec3f &nLight, const Spectrum &Le, float pdf);
  static Vertex MakeLight(const lsc::Light *l, const Interaction &it, const Spectrum &beta, float pdf);
  static Vertex MakeEscaped(const Ray &ray, const Spectrum &beta, float pdf);
  static Vertex MakeSurface(const SurfaceInteraction &si, const Spectrum &beta, float pdf, const Vertex &prev);
  static Vertex MakeMedium(const MediumInteraction &mi, const Spectrum &beta, float pdf, const Vertex &prev);
  // In place (a Vertex is ~300 bytes; building one aside and copying it in
  // costs more than filling it where it lives): InitCamera / InitLight on a
  // default-constructed vertex make what MakeCamera / MakeLight(it) return;
  // SetSurface makes this MakeSurface(si, beta, pdf, prev) when si already
  // holds the hit (with its BSDF), whatever the vertex held before.
  void InitCamera(const lsc::Camera *c, const Interaction &it, const Spectrum &beta);
  void InitLight(const lsc::Light *l, const Interaction &it, const Spectrum &beta, float pdf);
  void SetSurface(const Spectrum &beta, float pdf, const Vertex &prev);

  const Interaction &It() const { return si; }
  const Vec3f &p() const { return si.p; }
  float time() const { return si.time; }
  const Vec3f &ng() const { return si.n; }
  const Vec3f &ns() const { return type == VertexType::Surface ? si.shading.n : si.n; }
  bool IsOnSurface() const { return si.n != Vec3f(0, 0, 0); }
  // The light emitting at this vertex (area light of a surface, or the endpoint's light).
  const lsc::Light *Emitter() const {
    return type == VertexType::Light ? light : (type == VertexType::Surface ? si.areaLight : nullptr);
  }
  bool IsLight() const { return type == VertexType::Light || (type == VertexType::Surface && si.areaLight); }
  bool IsDeltaLight() const { return type == VertexType::Light && light && lsc::IsDeltaLight(light->flags); }
  bool IsInfiniteLight() const {
    return type == VertexType::Light &&
           (!light || (light->flags & (LIGHT_INFINITE | LIGHT_DELTA_DIRECTION)) != 0);
  }
  bool IsConnectible() const;
  Spectrum f(const Vertex &next, TransportMode mode) const;
  // Solid-angle density at this vertex -> area density at `next`.
  float ConvertDensity(float pdf, const Vertex &next) const;
  // Area density at `next` of sampling it from this vertex, coming from prev.
  float Pdf(const Scene &scene, const Vertex *prev, const Vertex &next) const;
  // This vertex is an emitter: area density at v of a light-subpath ray from it.
  float PdfLight(const Scene &scene, const Vertex &v) const;
  // This vertex is an emitter: density of it being the light subpath's origin.
  float PdfLightOrigin(const Scene &scene, const Vertex &v, const LightSampling &ls) const;
  // This vertex is an emitter: radiance towards v, by light group, times scale.
  void Le(const Scene &scene, const Vertex &v, const Spectrum &scale, GroupRadiance *out) const;
};

float CorrectShadingNormal(const SurfaceInteraction &si, const Vec3f &wo, const Vec3f &wi, TransportMode mode);

// Camera subpath with at most maxDepth vertices through raster point pFilm;
// ray differentials scaled by raySpread (pbrt-v3: 1/sqrt(spp)). The camera
// vertex is marked delta when the camera has no importance function, which
// removes the t = 1 strategy from every MIS weight.
int GenerateCameraSubpath(const Scene &scene, Sampler &sampler, MemoryArena &arena, int maxDepth,
                          const lsc::Camera &camera, Vec2f pFilm, float raySpread, Vertex *path);
// Light subpath with at most maxDepth vertices.
int GenerateLightSubpath(const Scene &scene, Sampler &sampler, MemoryArena &arena, int maxDepth, float time,
                         const LightSampling &ls, Vertex *path);

// The (s, t) strategy: adds the MIS-weighted contribution by light group to
// *out and returns its total. rasterBounds: film sample bounds (t = 1 points
// outside carry no importance). For t = 1, *pRaster receives the splat
// position. *misWeight (optional) receives the weight. MIS uses the balance
// heuristic as pbrt-v3's code does (power = true: power heuristic, beta 2).
Spectrum ConnectBDPT(const Scene &scene, Vertex *lightVertices, Vertex *cameraVertices, int s, int t,
                     const LightSampling &ls, const lsc::Camera &camera, const Bounds2i &rasterBounds,
                     Sampler &sampler, Vec2f *pRaster, GroupRadiance *out, float *misWeight = nullptr,
                     bool power = false);

}  // namespace lsc::bdpt
