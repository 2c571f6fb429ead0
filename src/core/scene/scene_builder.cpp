#include "scene/scene_builder.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "medium/medium.h"
#include "scene/light_groups.h"
#include "spectrum/spectrum_conversion.h"
#if __has_include("geometry/ply.h")
#include "geometry/ply.h"
#define LSC_HAVE_PLY 1
#endif

namespace lsc {

// ---------------------------------------------------------------- SceneBuildContext

void SceneBuildContext::Emit(Diagnostic::Severity sev, const SourceSpan &where, const std::string &msg) {
  std::lock_guard<std::mutex> lock(mutex_);
  diagnostics.push_back({sev, where, msg});
  // --quiet is pbrt-v3's "suppress all text output other than error messages".
  if (options.quiet && sev != Diagnostic::Severity::Error) return;
  const char *kind = sev == Diagnostic::Severity::Error ? "error" : sev == Diagnostic::Severity::Warning ? "warning" : "note";
  if (!repeats_.Admit(std::string(kind) + ": " + msg)) return;
  if (where.Valid()) std::fprintf(stderr, "%s: %s: %s\n", desc.Location(where).c_str(), kind, msg.c_str());
  else std::fprintf(stderr, "%s: %s\n", kind, msg.c_str());
}
void SceneBuildContext::FlushRepeats() {
  std::lock_guard<std::mutex> lock(mutex_);
  for (const auto &[key, n] : repeats_.TakeSuppressed())
    std::fprintf(stderr, "%s ... and %s more like it\n", key.c_str(), WithThousands(n).c_str());
}
void SceneBuildContext::Warning(const SourceSpan &w, const std::string &m) { Emit(Diagnostic::Severity::Warning, w, m); }
void SceneBuildContext::Error(const SourceSpan &w, const std::string &m) { Emit(Diagnostic::Severity::Error, w, m); }
void SceneBuildContext::Note(const SourceSpan &w, const std::string &m) { Emit(Diagnostic::Severity::Note, w, m); }

bool SceneBuildContext::LookupSpectrum(const ParamSet &ps, const std::string &name, Spectrum *out) {
  std::string err;
  if (ParamSpectrum(ps, name, out, desc.searchDirectory, &err)) return true;
  if (!err.empty()) {
    const Param *p = ps.FindAnyType(name);
    Error(p ? p->span : SourceSpan{}, err);
  }
  return false;
}

std::shared_ptr<Material> SceneBuildContext::GetMaterial(int index) {
  if (index < 0 || size_t(index) >= desc.materials.size()) return nullptr;
  if (materials.size() < desc.materials.size()) {
    materials.resize(desc.materials.size());
    materialBuilt.resize(desc.materials.size(), 0);
  }
  if (materialBuilt[size_t(index)]) return materials[size_t(index)];
  materialBuilt[size_t(index)] = 1;  // also guards against mix cycles
  const MaterialEntity &m = desc.materials[size_t(index)];
  TextureParams tp(m.params, *this, m.span);
  const MaterialFactory *f = MaterialRegistry::Instance().Find(m.type);
  if (!f) {
    Warning(m.span, "material \"" + m.type + "\" unknown or not supported; using \"matte\"");
    f = MaterialRegistry::Instance().Find("matte");
    ParamSet empty;
    TextureParams tpe(empty, *this, m.span);
    materials[size_t(index)] = (*f)(m, tpe);
    m.params.MarkAllUsed();
    return materials[size_t(index)];
  }
  materials[size_t(index)] = (*f)(m, tp);
  return materials[size_t(index)];
}

void WarnUnusedParameters(const ParamSet &params, SceneBuildContext &ctx) {
  for (const Param *p : params.Unused()) ctx.Warning(p->span, "parameter \"" + p->name + "\" not used");
}

// ---------------------------------------------------------------- Scene

Scene::~Scene() {
  for (auto &o : objects)
    if (o.scene) rtcReleaseScene(o.scene);
  if (root) rtcReleaseScene(root);
  if (device) rtcReleaseDevice(device);
}

uint64_t Scene::NextUid() {
  static std::atomic<uint64_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

void Scene::CountRay() const {
  // TBB keeps each thread's element at a fixed address for the container's
  // lifetime; uid_ is unique per Scene, so a cached slot is never stale.
  struct Cache {
    uint64_t scene = 0;
    int64_t *slot = nullptr;
  };
  thread_local Cache cache;
  if (cache.scene != uid_) {
    cache.slot = &rayCounter.local();
    cache.scene = uid_;
  }
  ++*cache.slot;
}

int64_t Scene::RayCount() const {
  int64_t n = 0;
  for (auto v : rayCounter) n += v;
  return n;
}

void Scene::WorldBound(Vec3f *center, float *radius) const {
  if (bounds.Empty()) {
    *center = Vec3f(0, 0, 0);
    *radius = 0;
    return;
  }
  *center = bounds.Center();
  *radius = Distance(*center, bounds.pMax);
}

// Embree wants ray times in [0, 1]: TransformTimes map onto it (every
// AnimatedTransform shares them and clamps to them, so nothing is lost).
static inline float EmbreeTime(float t, float t0, float t1) {
  if (!(t1 > t0)) return t > t0 ? 1.f : 0.f;
  return Clamp((t - t0) / (t1 - t0), 0.f, 1.f);
}

// Embree asserts (and aborts the process, exit 134) on a ray it considers
// invalid: a NaN or |component| > 1.844e18 in the origin or direction, a NaN
// tfar (RayK::valid()). Such a ray comes only from degenerate input the
// builder did not catch; it is counted and treated as hitting nothing.
static inline bool EmbreeAcceptsRay(float ox, float oy, float oz, float dx, float dy, float dz, float tfar) {
  constexpr float kLarge = 1.8e18f;  // Embree's FLT_LARGE is 1.844e18
  auto ok = [](float v) { return std::abs(v) <= kLarge; };
  return ok(ox) && ok(oy) && ok(oz) && ok(dx) && ok(dy) && ok(dz) && !std::isnan(tfar);
}
static inline bool EmbreeAcceptsRay(const Ray &r) {
  return EmbreeAcceptsRay(r.o.x, r.o.y, r.o.z, r.d.x, r.d.y, r.d.z, r.tMax);
}
static inline bool EmbreeAcceptsOrigin(const Ray &r) {
  return EmbreeAcceptsRay(r.o.x, r.o.y, r.o.z, 0.f, 0.f, 0.f, 0.f);
}

void Scene::CountInvalidRay(bool shadowRay, bool originOk) const {
  invalidRays.fetch_add(1, std::memory_order_relaxed);
  const RayBlame &b = tlsRayBlame;
  std::pair<int, int> key{int(b.surfaceKind), b.surfaceKind == RayBlame::kCamera ? -1 : b.surface};
  if (shadowRay && originOk && b.light >= 0) key = {int(RayBlame::kLight), b.light};
  if (key.first != int(RayBlame::kCamera) && key.second < 0) key = {int(RayBlame::kUnknown), -1};
  std::lock_guard<std::mutex> lock(invalidMutex_);
  ++invalidByBlame_[key];
}

std::vector<Scene::InvalidRayCount> Scene::InvalidRaysByBlame() const {
  std::vector<InvalidRayCount> out;
  std::lock_guard<std::mutex> lock(invalidMutex_);
  for (const auto &[key, n] : invalidByBlame_) out.push_back({RayBlame::Kind(key.first), key.second, n});
  std::stable_sort(out.begin(), out.end(),
                   [](const InvalidRayCount &a, const InvalidRayCount &b) { return a.rays > b.rays; });
  return out;
}

static inline void FillRay(const Ray &r, float time01, RTCRay *ray) {
  ray->org_x = r.o.x; ray->org_y = r.o.y; ray->org_z = r.o.z;
  ray->dir_x = r.d.x; ray->dir_y = r.d.y; ray->dir_z = r.d.z;
  ray->tnear = 0.f;
  ray->tfar = r.tMax;
  ray->time = time01;
  ray->mask = 0xffffffffu;
  ray->id = 0;
  ray->flags = 0;
}

// Memory for the meshes' cached per-triangle frames, scene-wide (~335 K
// triangles; meshes beyond it compute theirs per hit).
static constexpr size_t kFrameCacheBudget = size_t(32) << 20;

namespace {
// An Embree hit and the geometry it is on.
struct EmbreeHit {
  RTCRayHit rh;
  const GeometryRecord *g = nullptr;
  const GeometryRecord *inst = nullptr;
};
}  // namespace

// Closest hit of r in the scene (blamed on its shape); false when there is
// none. The ray is counted and checked before (Scene::CountTraceable).
static bool TraceClosest(const Scene &scene, const Ray &r, EmbreeHit *h) {
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  RTCRayHit &rh = h->rh;
  FillRay(r, EmbreeTime(r.time, scene.motionTime0, scene.motionTime1), &rh.ray);
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(scene.root, &ictx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return false;
  if (rh.hit.instID[0] != RTC_INVALID_GEOMETRY_ID) {
    h->inst = &scene.rootGeoms[rh.hit.instID[0]];
    h->g = &scene.objects[size_t(h->inst->object)].geoms[rh.hit.geomID];
  } else {
    h->g = &scene.rootGeoms[rh.hit.geomID];
  }
  BlameHitShape(h->g->shape);
  return true;
}

// The area light at a hit, if any.
static const AreaLight *HitAreaLight(const Scene &scene, const EmbreeHit &h) {
  const GeometryRecord *g = h.g;
  if (g->firstLight < 0) return nullptr;
  size_t li = size_t(g->firstLight) + (g->kind == GeometryRecord::Kind::Mesh ? h.rh.hit.primID : 0);
  return li < scene.areaLightTable.size() ? scene.areaLightTable[li] : nullptr;
}

// Fills si for the hit h of r.
static void FillInteraction(const Ray &r, const EmbreeHit &h, const AreaLight *areaLight, SurfaceInteraction *si) {
  const GeometryRecord *g = h.g, *inst = h.inst;
  // A moving instance's frame at the ray's time (Embree found the hit in it).
  Transform instanceToWorld;
  if (inst) instanceToWorld = inst->motion ? inst->motion->Interpolate(r.time) : inst->instanceToWorld;
  Ray local = inst ? Inverse(instanceToWorld).ApplyRay(r) : r;
  float tHit = h.rh.ray.tfar;
  *si = SurfaceInteraction();
  if (g->kind == GeometryRecord::Kind::Mesh) {
    float u = h.rh.hit.u, v = h.rh.hit.v;
    g->mesh->ComputeInteraction(int(h.rh.hit.primID), 1 - u - v, u, v, -local.d, r.time, si);
  } else {
    g->analytic->ComputePrimitiveInteraction(int(h.rh.hit.primID), local, tHit, si);
  }
  if (inst) TransformInteraction(instanceToWorld, si);
  si->wo = -r.d;  // pbrt-v3 keeps wo unnormalised
  si->material = g->material;
  if (g->mediumTransition) {
    si->mediumInside = g->mediumInside;
    si->mediumOutside = g->mediumOutside;
  } else {
    si->mediumInside = si->mediumOutside = r.medium;
  }
  si->areaLight = areaLight;
}

bool Scene::CountTraceable(const Ray &r, bool shadowRay) const {
  CountRay();
  if (EmbreeAcceptsRay(r)) return true;
  CountInvalidRay(shadowRay, EmbreeAcceptsOrigin(r));
  return false;
}

bool Scene::Intersect(const Ray &r, SurfaceInteraction *si) const {
  if (!CountTraceable(r, false)) return false;
  EmbreeHit h;
  if (!TraceClosest(*this, r, &h)) return false;
  FillInteraction(r, h, HitAreaLight(*this, h), si);
  return true;
}

bool Scene::IntersectEmitter(const Ray &r, const Light &light, SurfaceInteraction *si) const {
  if (!CountTraceable(r, false)) return false;
  EmbreeHit h;
  if (!TraceClosest(*this, r, &h)) return false;
  const AreaLight *areaLight = HitAreaLight(*this, h);
  if (areaLight && areaLight == &light) FillInteraction(r, h, areaLight, si);
  else si->areaLight = nullptr;
  return true;
}

bool Scene::IntersectP(const Ray &r) const {
  if (!CountTraceable(r, true)) return false;
  RTCIntersectContext ictx;
  rtcInitIntersectContext(&ictx);
  RTCRay ray;
  FillRay(r, EmbreeTime(r.time, motionTime0, motionTime1), &ray);
  rtcOccluded1(root, &ictx, &ray);
  return ray.tfar < 0;  // Embree sets tfar = -inf on a hit
}

// ---------------------------------------------------------------- Embree callbacks

namespace {

// Pads b by a relative epsilon (Embree's traversal is not conservative for
// exactly tight boxes) into Embree's bounds.
void SetPaddedBounds(const Bounds3f &b, const RTCBoundsFunctionArguments *args) {
  Vec3f pad = (Abs(b.pMin) + Abs(b.pMax)) * 1e-6f + Vec3f(1e-7f, 1e-7f, 1e-7f);
  args->bounds_o->lower_x = b.pMin.x - pad.x; args->bounds_o->lower_y = b.pMin.y - pad.y;
  args->bounds_o->lower_z = b.pMin.z - pad.z;
  args->bounds_o->upper_x = b.pMax.x + pad.x; args->bounds_o->upper_y = b.pMax.y + pad.y;
  args->bounds_o->upper_z = b.pMax.z + pad.z;
}

void AnalyticBounds(const RTCBoundsFunctionArguments *args) {
  SetPaddedBounds(static_cast<const AnalyticShape *>(args->geometryUserPtr)->PrimitiveWorldBound(int(args->primID)),
                  args);
}

void AnalyticIntersect(const RTCIntersectFunctionNArguments *args) {
  if (!args->valid[0]) return;
  auto *shape = static_cast<const AnalyticShape *>(args->geometryUserPtr);
  RTCRayHit *rh = reinterpret_cast<RTCRayHit *>(args->rayhit);
  Ray r(Vec3f(rh->ray.org_x, rh->ray.org_y, rh->ray.org_z), Vec3f(rh->ray.dir_x, rh->ray.dir_y, rh->ray.dir_z),
        rh->ray.tfar);
  float t;
  if (!shape->IntersectPrimitive(int(args->primID), r, &t) || t <= rh->ray.tnear) return;
  rh->ray.tfar = t;
  rh->hit.u = 0;
  rh->hit.v = 0;
  rh->hit.Ng_x = 0; rh->hit.Ng_y = 0; rh->hit.Ng_z = 1;
  rh->hit.primID = args->primID;
  rh->hit.geomID = args->geomID;
  rh->hit.instID[0] = args->context->instID[0];
}

void AnalyticOccluded(const RTCOccludedFunctionNArguments *args) {
  if (!args->valid[0]) return;
  auto *shape = static_cast<const AnalyticShape *>(args->geometryUserPtr);
  RTCRay *ray = reinterpret_cast<RTCRay *>(args->ray);
  Ray r(Vec3f(ray->org_x, ray->org_y, ray->org_z), Vec3f(ray->dir_x, ray->dir_y, ray->dir_z), ray->tfar);
  float t;
  if (shape->IntersectPrimitive(int(args->primID), r, &t) && t > ray->tnear) ray->tfar = -INFINITY;
}

// Alpha cut-outs (pbrt-v3: a hit where the alpha texture is 0 is ignored).
void AlphaFilter(const RTCFilterFunctionNArguments *args) {
  if (!args->valid[0]) return;
  auto *mesh = static_cast<const TriangleMesh *>(args->geometryUserPtr);
  RTCHit *hit = reinterpret_cast<RTCHit *>(args->hit);
  RTCRay *ray = reinterpret_cast<RTCRay *>(args->ray);
  SurfaceInteraction si;
  float u = hit->u, v = hit->v;
  mesh->ComputeInteraction(int(hit->primID), 1 - u - v, u, v, Vec3f(-ray->dir_x, -ray->dir_y, -ray->dir_z), 0, &si);
  if (mesh->alphaMask->Evaluate(si) == 0) args->valid[0] = 0;
}

// Moving instances (scene.h MovingInstance): the ray goes into the object's
// space with the transform at its time; the hit is recorded as an instance
// hit (instID = this geometry) so Scene::Intersect finds the object's record.
Ray MovingLocalRay(const MovingInstance &mi, const RTCRay &ray, Transform *worldToLocal) {
  float time = Lerp(ray.time, mi.time0, mi.time1);
  *worldToLocal = Inverse(mi.motion.Interpolate(time));
  return worldToLocal->ApplyRay(
      Ray(Vec3f(ray.org_x, ray.org_y, ray.org_z), Vec3f(ray.dir_x, ray.dir_y, ray.dir_z), ray.tfar, time));
}
void SetLocalRay(const RTCRay &world, const Ray &local, RTCRay *out) {
  *out = world;
  out->org_x = local.o.x; out->org_y = local.o.y; out->org_z = local.o.z;
  out->dir_x = local.d.x; out->dir_y = local.d.y; out->dir_z = local.d.z;
  out->time = 0.f;  // the object's own geometry does not move
}

void MovingBounds(const RTCBoundsFunctionArguments *args) {
  auto *mi = static_cast<const MovingInstance *>(args->geometryUserPtr);
  SetPaddedBounds(mi->motion.MotionBounds(mi->objectBounds), args);
}

void MovingIntersect(const RTCIntersectFunctionNArguments *args) {
  if (!args->valid[0]) return;
  auto *mi = static_cast<const MovingInstance *>(args->geometryUserPtr);
  RTCRayHit *rh = reinterpret_cast<RTCRayHit *>(args->rayhit);
  Transform w2l;
  Ray local = MovingLocalRay(*mi, rh->ray, &w2l);
  if (!EmbreeAcceptsRay(local)) return;  // a singular motion transform
  RTCRayHit lh;
  SetLocalRay(rh->ray, local, &lh.ray);
  lh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  lh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect1(mi->object, &ctx, &lh);
  // The direction is not renormalised, so t is the same along both rays.
  if (lh.hit.geomID == RTC_INVALID_GEOMETRY_ID || !(lh.ray.tfar < rh->ray.tfar)) return;
  rh->ray.tfar = lh.ray.tfar;
  rh->hit = lh.hit;
  rh->hit.instID[0] = args->geomID;
}

void MovingOccluded(const RTCOccludedFunctionNArguments *args) {
  if (!args->valid[0]) return;
  auto *mi = static_cast<const MovingInstance *>(args->geometryUserPtr);
  RTCRay *ray = reinterpret_cast<RTCRay *>(args->ray);
  Transform w2l;
  Ray local = MovingLocalRay(*mi, *ray, &w2l);
  if (!EmbreeAcceptsRay(local)) return;
  RTCRay lr;
  SetLocalRay(*ray, local, &lr);
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcOccluded1(mi->object, &ctx, &lr);
  if (lr.tfar < 0) ray->tfar = -INFINITY;
}

void EmbreeError(void *, RTCError code, const char *str) {
  std::fprintf(stderr, "error: Embree: %d: %s\n", int(code), str ? str : "");
}

// ---------------------------------------------------------------- builder

// A transform with finite entries and an inverse.
bool Invertible(const Transform &t) {
  const Matrix4 &m = t.Matrix();
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j)
      if (!std::isfinite(m.m[i][j])) return false;
  Matrix4 inv;
  return Inverse(m, &inv);
}

class Builder {
 public:
  Builder(const SceneDescription &desc, const BuildOptions &opts) : desc_(desc), opts_(opts) {}

  std::unique_ptr<Scene> Build() {
    scene_ = std::make_unique<Scene>();
    Scene &s = *scene_;
    s.desc = &desc_;
    s.ctx = std::make_unique<SceneBuildContext>(desc_, opts_);
    ctx_ = s.ctx.get();
    s.device = rtcNewDevice("threads=0,isa=avx2,verbose=0");
    if (!s.device) s.device = rtcNewDevice(nullptr);
    rtcSetDeviceErrorFunction(s.device, EmbreeError, nullptr);
    s.root = NewScene();
    s.motionTime0 = desc_.transformStartTime;
    s.motionTime1 = desc_.transformEndTime;

    std::vector<Diagnostic> groupDiagnostics;
    s.lightGroups = BuildLightGroups(desc_, &groupDiagnostics);
    for (const Diagnostic &d : groupDiagnostics) ctx_->Warning(d.span, d.message);
    lightToGroup_ = LightGroupIndexOfLights(s.lightGroups, desc_.lights.size());

    BuildFilmAndFilter();
    BuildMedia();
    BuildCamera();
    BuildSampler();
    BuildTextures();
    BuildNamedMaterials();
    BuildShapes();
    BuildInstances();
    BuildLights();

    rtcCommitScene(s.root);
    RTCBounds rb;
    rtcGetSceneBounds(s.root, &rb);
    if (rb.lower_x <= rb.upper_x) {
      s.bounds.Expand(Vec3f(rb.lower_x, rb.lower_y, rb.lower_z));
      s.bounds.Expand(Vec3f(rb.upper_x, rb.upper_y, rb.upper_z));
    }
    std::set<int> infinitePower;
    for (auto &l : s.lights) {
      l->sceneIndex = int(&l - s.lights.data());
      l->Preprocess(s);
      if (l->flags & LIGHT_INFINITE) s.infiniteLights.push_back(l.get());
      // Float overflow (an intensity of 1e38): every sample of this light
      // would be infinite and dropped, as pbrt-v3 drops them: a black image.
      Spectrum power = l->Power();
      if (!(std::isfinite(power.r) && std::isfinite(power.g) && std::isfinite(power.b)) && l->descIndex >= 0 &&
          infinitePower.insert(l->descIndex).second)
        ctx_->Error(desc_.lights[size_t(l->descIndex)].span,
                    "the light's power overflows single precision (it is not finite): its samples would be dropped");
    }
    ReportUnused();
    ctx_->FlushRepeats();
    return std::move(scene_);
  }

 private:
  RTCScene NewScene() {
    RTCScene sc = rtcNewScene(scene_->device);
    rtcSetSceneFlags(sc, RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(sc, RTC_BUILD_QUALITY_HIGH);
    return sc;
  }

  void BuildFilmAndFilter() {
    Scene &s = *scene_;
    const Entity &f = desc_.film;
    if (!f.type.empty() && f.type != "image" && f.type != "rgb" && f.type != "gbuffer")
      ctx_->Warning(f.span, "film \"" + f.type + "\" unknown; using \"image\"");
    if (f.type == "gbuffer")
      ctx_->Warning(f.span, "film \"gbuffer\" (pbrt-v4) is rendered as \"image\": the output holds the beauty and "
                            "the light groups, no geometry channels (albedo, normals, depth)");
    TextureParams tp(f.params, *ctx_, f.span);
    FilmParams fp;
    fp.xResolution = tp.GetInt("xresolution", 1280);
    fp.yResolution = tp.GetInt("yresolution", 720);
    if (opts_.quick) {
      fp.xResolution = std::max(1, fp.xResolution / 4);
      fp.yResolution = std::max(1, fp.yResolution / 4);
    }
    if (fp.xResolution <= 0 || fp.yResolution <= 0) {
      ctx_->Error(f.span, "film resolution must be positive; using 1280x720");
      fp.xResolution = 1280;
      fp.yResolution = 720;
    }
    // Camera samples are float raster positions (pbrt-v3's CameraSample):
    // past 2^24 pixels per axis they cannot address neighbouring pixels, and
    // the film's pixel arithmetic would approach the int range.
    for (int *r : {&fp.xResolution, &fp.yResolution})
      if (*r > kMaxFilmResolution) {
        ctx_->Error(f.span, std::string(r == &fp.xResolution ? "xresolution " : "yresolution ") + std::to_string(*r) +
                                " is over the limit of " + std::to_string(kMaxFilmResolution) +
                                " pixels per axis (camera samples are float raster positions); using the limit");
        *r = kMaxFilmResolution;
      }
    std::vector<float> cr = f.params.GetFloats("cropwindow");
    if (cr.size() == 4) {
      fp.crop[0] = Clamp(std::min(cr[0], cr[1]), 0.f, 1.f);
      fp.crop[1] = Clamp(std::max(cr[0], cr[1]), 0.f, 1.f);
      fp.crop[2] = Clamp(std::min(cr[2], cr[3]), 0.f, 1.f);
      fp.crop[3] = Clamp(std::max(cr[2], cr[3]), 0.f, 1.f);
    } else if (!cr.empty()) {
      ctx_->Error(f.span, std::to_string(cr.size()) + " values supplied for \"cropwindow\". Expected 4.");
    }
    if (opts_.haveCrop)
      for (int i = 0; i < 4; ++i) fp.crop[i] = Clamp(opts_.crop[i], 0.f, 1.f);
    fp.filename = tp.GetString("filename", "");
    fp.scale = tp.GetFloat("scale", 1.f);
    fp.diagonal = tp.GetFloat("diagonal", 35.f);
    fp.maxSampleLuminance = tp.GetFloat("maxsampleluminance", INFINITY);
    s.filmParams = fp;

    const Entity &pf = desc_.filter;
    std::string ftype = pf.type.empty() ? "box" : pf.type;
    const FilterFactory *ff = FilterRegistry::Instance().Find(ftype);
    if (!ff) {
      ctx_->Error(pf.span, "filter \"" + ftype + "\" unknown; using \"box\"");
      ff = FilterRegistry::Instance().Find("box");
      pf.params.MarkAllUsed();
    }
    if (ff) {
      ParamSet empty;
      std::vector<FilterProblem> problems;
      s.filter = (*ff)(ff == FilterRegistry::Instance().Find(ftype) ? pf.params : empty, &problems);
      for (const FilterProblem &p : problems) {
        const Param *param = pf.params.FindAnyType(p.param);
        ctx_->Error(param ? param->span : pf.span, p.message);
      }
    }
    if (!s.filter) {
      struct Box : Filter {
        Box() : Filter(Vec2f(0.5f, 0.5f)) {}
        float Evaluate(Vec2f) const override { return 1; }
      };
      s.filter = std::make_unique<Box>();
    }
  }

  void BuildCamera() {
    Scene &s = *scene_;
    const CameraEntity &c = desc_.camera;
    std::string type = c.type.empty() ? "perspective" : c.type;
    const CameraFactory *f = CameraRegistry::Instance().Find(type);
    if (!f) {
      ctx_->Error(c.span, "camera \"" + type + "\" unknown or not supported; using \"perspective\"");
      f = CameraRegistry::Instance().Find("perspective");
      c.params.MarkAllUsed();
    }
    FilmGeometry fg{s.filmParams.xResolution, s.filmParams.yResolution, s.filmParams.diagonal};
    ParamSet empty;
    bool known = CameraRegistry::Instance().Find(type) != nullptr;
    TextureParams tp(known ? c.params : empty, *ctx_, c.span);
    s.camera = (*f)(c.cameraToWorld, tp, fg);
    s.cameraMedium = LookupMedium(c.medium);
  }

  // MakeNamedMedium: built in file order; a later definition of a name
  // replaces an earlier one (pbrt-v3 warns and overwrites).
  void BuildMedia() {
    Scene &s = *scene_;
    for (const MediumEntity &m : desc_.media) {
      TextureParams tp(m.params, *ctx_, m.span);
      std::shared_ptr<Medium> medium;
      if (const MediumFactory *f = MediumRegistry::Instance().Find(m.type)) {
        medium = (*f)(m, tp);
      } else {
        ctx_->Error(m.span, "medium \"" + m.type + "\" unknown; the medium is vacuum");
        m.params.MarkAllUsed();
      }
      if (mediaByName_.count(m.name))
        ctx_->Warning(m.span, "named medium \"" + m.name + "\" redefined");
      mediaByName_[m.name] = medium.get();
      s.media.push_back(medium);
    }
  }
  // "" = vacuum; undefined names (the parser warned) are vacuum too.
  const Medium *LookupMedium(const std::string &name) const {
    auto it = mediaByName_.find(name);
    return it != mediaByName_.end() ? it->second : nullptr;
  }

  void BuildSampler() {
    Scene &s = *scene_;
    const Entity &e = desc_.sampler;
    std::string type = e.type.empty() ? "halton" : e.type;
    const SamplerFactory *f = SamplerRegistry::Instance().Find(type);
    if (!f) {
      // pbrt-v3 stops here without an image (behaviour 8); lsc goes on with its default.
      ctx_->Error(e.span, "sampler \"" + type + "\" unknown; using \"halton\"");
      f = SamplerRegistry::Instance().Find("halton");
      e.params.MarkAllUsed();
    }
    if (!f) return;
    // The film knows the sample bounds.
    LightGroupFilm film(s.filmParams, *s.filter, {}, 1, /*windowRows=*/0);  // bounds only, no pixels
    SamplerContext sc;
    sc.sampleBounds = film.SampleBounds();
    sc.sppOverride = samplerSppOverride;
    sc.seed = samplerSeed;
    std::vector<std::string> warnings;
    sc.warnings = &warnings;
    ParamSet empty;
    bool known = SamplerRegistry::Instance().Find(type) != nullptr;
    s.sampler = (*f)(known ? e.params : empty, sc);
    for (auto &w : warnings) ctx_->Warning(e.span, w);
  }

  void BuildTextures() {
    SceneBuildContext &c = *ctx_;
    c.floatTextures.resize(desc_.textures.size());
    c.spectrumTextures.resize(desc_.textures.size());
    for (size_t i = 0; i < desc_.textures.size(); ++i) {
      const TextureEntity &t = desc_.textures[i];
      TextureParams tp(t.params, c, t.span);
      if (t.isFloat) {
        const FloatTextureFactory *f = FloatTextureRegistry::Instance().Find(t.type);
        if (!f) {
          c.Error(t.span, "float texture type \"" + t.type + "\" unknown or not supported");
          t.params.MarkAllUsed();
          continue;
        }
        c.floatTextures[i] = (*f)(t.textureToWorld, tp);
      } else {
        const SpectrumTextureFactory *f = SpectrumTextureRegistry::Instance().Find(t.type);
        if (!f) {
          c.Error(t.span, "spectrum texture type \"" + t.type + "\" unknown or not supported");
          t.params.MarkAllUsed();
          continue;
        }
        c.spectrumTextures[i] = (*f)(t.textureToWorld, tp);
      }
    }
  }

  void BuildNamedMaterials() {
    // pbrt-v3 creates named materials at MakeNamedMaterial (so their
    // parameters are checked even when unused by any shape).
    for (size_t i = 0; i < desc_.materials.size(); ++i)
      if (!desc_.materials[i].name.empty()) ctx_->GetMaterial(int(i));
  }

  // Adds one shape, placed by objectToWorld, to an Embree scene; returns
  // false when skipped. noAreaLight: why the shape may not emit (nullptr:
  // it may).
  bool AddShape(int shapeIndex, const Transform &objectToWorld, RTCScene target,
                std::vector<GeometryRecord> *records, const char *noAreaLight) {
    Scene &s = *scene_;
    const ShapeEntity &sh = desc_.shapes[size_t(shapeIndex)];
    const ShapeFactory *f = ShapeRegistry::Instance().Find(sh.type);
    if (!f) {
      ctx_->Warning(sh.span, "shape \"" + sh.type + "\" unknown or not supported yet; skipping it");
      sh.params.MarkAllUsed();
      return false;
    }
    TextureParams tp(sh.params, *ctx_, sh.span);
    ShapeBuildResult r = (*f)(objectToWorld, sh.reverseOrientation, tp);
    // A skipped shape's area light is not built: its parameters are not
    // "unused" (the shape's message said why).
    auto skip = [&] {
      if (sh.areaLight >= 0) desc_.lights[size_t(sh.areaLight)].params.MarkAllUsed();
      return false;
    };
    if (!r.mesh && !r.analytic) return skip();
    if (r.analytic && !Invertible(objectToWorld)) {
      // A quadric lives in its object space: under Scale 0 0 0 (or any
      // singular or non-finite CTM) its world-space points and normals are
      // NaN or 0, which would reach Embree as NaN rays.
      ctx_->Warning(sh.span, "shape \"" + sh.type + "\" has a singular transform (a Scale with a 0?); skipping it");
      return skip();
    }
    GeometryRecord rec;
    rec.shape = shapeIndex;
    auto material = ctx_->GetMaterial(sh.material);
    rec.material = material.get();
    rec.mediumTransition = sh.media.IsTransition();
    rec.mediumInside = LookupMedium(sh.media.inside);
    rec.mediumOutside = LookupMedium(sh.media.outside);

    RTCGeometry geom;
    std::vector<std::shared_ptr<Shape>> prims;
    if (r.mesh) {
      const TriangleMesh &m = *r.mesh;
      if (m.NumTriangles() == 0) return false;
      // Meshes whose frames fit the scene's budget get them cached: 100
      // bytes a triangle read per hit instead of its uv parametrisation,
      // face normal and (flat triangles) shading frame recomputed
      // (ComputeInteraction was 12-13 % of the refs cornell box's profile).
      if (m.FrameCacheBytes() <= kFrameCacheBudget - frameCacheBytes_) {
        r.mesh->CacheFrames();
        frameCacheBytes_ += m.FrameCacheBytes();
      }
      geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_TRIANGLE);
      float *vb = static_cast<float *>(
          rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.p.size()));
      for (size_t i = 0; i < m.p.size(); ++i) {
        vb[3 * i] = m.p[i].x; vb[3 * i + 1] = m.p[i].y; vb[3 * i + 2] = m.p[i].z;
      }
      unsigned *ib = static_cast<unsigned *>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), size_t(m.NumTriangles())));
      for (size_t i = 0; i < m.indices.size(); ++i) ib[i] = unsigned(m.indices[i]);
      if (m.alphaMask) {
        rtcSetGeometryUserData(geom, r.mesh.get());
        rtcSetGeometryIntersectFilterFunction(geom, AlphaFilter);
        rtcSetGeometryOccludedFilterFunction(geom, AlphaFilter);
      }
      rec.kind = GeometryRecord::Kind::Mesh;
      rec.mesh = r.mesh.get();
      s.meshes.push_back(r.mesh);
      if (sh.areaLight >= 0) {
        // A triangle of zero area emits nothing, and sampling it divides by
        // its area: it stays geometry but does not emit.
        int64_t flat = 0;
        for (int t = 0; t < m.NumTriangles(); ++t) {
          auto tri = std::make_shared<Triangle>(r.mesh.get(), t);
          if (tri->Area() > 0 && std::isfinite(tri->Area())) {
            prims.push_back(tri);
          } else {
            prims.push_back(nullptr);
            ++flat;
          }
        }
        if (flat > 0)
          ctx_->Warning(sh.span, std::to_string(flat) + " of " + std::to_string(m.NumTriangles()) +
                                     " triangles of this area light have zero area; they do not emit");
      }
    } else {
      geom = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_USER);
      rtcSetGeometryUserPrimitiveCount(geom, unsigned(r.analytic->NumPrimitives()));
      rtcSetGeometryUserData(geom, r.analytic.get());
      rtcSetGeometryBoundsFunction(geom, AnalyticBounds, nullptr);
      rtcSetGeometryIntersectFunction(geom, AnalyticIntersect);
      rtcSetGeometryOccludedFunction(geom, AnalyticOccluded);
      rec.kind = GeometryRecord::Kind::Analytic;
      rec.analytic = r.analytic.get();
      s.analyticShapes.push_back(r.analytic);
      if (sh.areaLight >= 0) prims.push_back(r.analytic);
    }
    rtcSetGeometryBuildQuality(geom, RTC_BUILD_QUALITY_HIGH);
    rtcCommitGeometry(geom);
    unsigned id = rtcAttachGeometry(target, geom);
    rtcReleaseGeometry(geom);

    if (sh.areaLight >= 0) {
      if (noAreaLight) {
        ctx_->Warning(sh.span, noAreaLight);
      } else {
        AddAreaLights(sh, prims, &rec);
      }
    }
    if (records->size() <= id) records->resize(id + 1);
    (*records)[id] = rec;
    return true;
  }

  void AddAreaLights(const ShapeEntity &sh, const std::vector<std::shared_ptr<Shape>> &prims, GeometryRecord *rec) {
    Scene &s = *scene_;
    const LightEntity &le = desc_.lights[size_t(sh.areaLight)];
    float scale = LightScale(sh.areaLight);
    const AreaLightFactory *f = AreaLightRegistry::Instance().Find(le.type);
    if (!f) {
      WarnOnce(le, "area light \"" + le.type + "\" unknown or not supported; the shape does not emit");
      le.params.MarkAllUsed();
      return;
    }
    if (scale == 0) {
      le.params.MarkAllUsed();
      return;
    }
    TextureParams tp(le.params, *ctx_, le.span);
    rec->firstLight = int(s.areaLightTable.size());
    for (auto &p : prims) {
      if (!p) {
        s.areaLightTable.push_back(nullptr);
        continue;
      }
      std::shared_ptr<AreaLight> l = (*f)(le, tp, p, scale);
      if (!l) {
        s.areaLightTable.push_back(nullptr);
        continue;
      }
      l->group = lightToGroup_[size_t(sh.areaLight)];
      l->descIndex = sh.areaLight;
      l->medium = LookupMedium(le.outsideMedium);
      s.areaLightTable.push_back(l.get());
      s.lights.push_back(l);
    }
  }

  void WarnOnce(const LightEntity &le, const std::string &msg) {
    if (warnedLights_.insert(&le).second) ctx_->Warning(le.span, msg);
  }

  float LightScale(int lightIndex) const {
    if (opts_.lightScale.empty()) return 1.f;
    if (lightIndex < 0 || size_t(lightIndex) >= opts_.lightScale.size()) return 1.f;
    return opts_.lightScale[size_t(lightIndex)];
  }

  void BuildShapes() {
    Scene &s = *scene_;
    s.objects.resize(desc_.objects.size());
    for (size_t i = 0; i < desc_.shapes.size(); ++i) {
      const ShapeEntity &sh = desc_.shapes[i];
      if (sh.object >= 0) continue;  // built with its object, when instanced
      if (sh.objectToWorld.IsAnimated()) {
        AddMovingShape(int(i));
        continue;
      }
      AddShape(int(i), sh.objectToWorld.start, s.root, &s.rootGeoms, nullptr);
    }
  }

  // pbrt-v3: an animated shape is made in its own object space and placed
  // by a TransformedPrimitive with the animated CTM; it does not emit.
  void AddMovingShape(int shapeIndex) {
    Scene &s = *scene_;
    const ShapeEntity &sh = desc_.shapes[size_t(shapeIndex)];
    int object = int(s.objects.size());
    s.objects.emplace_back();
    RTCScene os = NewScene();
    s.objects.back().scene = os;
    AddShape(shapeIndex, Transform(), os, &s.objects.back().geoms,
             "ignoring the area light of an animated shape (pbrt-v3 does the same)");
    rtcCommitScene(os);
    if (s.objects.back().geoms.empty()) return;
    AddMovingInstance(object, sh.objectToWorld);
  }

  void AddMovingInstance(int object, const AnimatedTransform &motion) {
    Scene &s = *scene_;
    auto mi = std::make_unique<MovingInstance>();
    mi->object = s.objects[size_t(object)].scene;
    mi->motion = motion;
    mi->time0 = desc_.transformStartTime;
    mi->time1 = desc_.transformEndTime;
    RTCBounds rb;
    rtcGetSceneBounds(mi->object, &rb);
    mi->objectBounds.Expand(Vec3f(rb.lower_x, rb.lower_y, rb.lower_z));
    mi->objectBounds.Expand(Vec3f(rb.upper_x, rb.upper_y, rb.upper_z));
    RTCGeometry g = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_USER);
    rtcSetGeometryUserPrimitiveCount(g, 1);
    rtcSetGeometryUserData(g, mi.get());
    rtcSetGeometryBoundsFunction(g, MovingBounds, nullptr);
    rtcSetGeometryIntersectFunction(g, MovingIntersect);
    rtcSetGeometryOccludedFunction(g, MovingOccluded);
    rtcCommitGeometry(g);
    unsigned id = rtcAttachGeometry(s.root, g);
    rtcReleaseGeometry(g);
    GeometryRecord rec;
    rec.kind = GeometryRecord::Kind::Instance;
    rec.object = object;
    rec.instanceToWorld = motion.start;
    rec.worldToInstance = Inverse(motion.start);
    rec.motion = &mi->motion;
    if (s.rootGeoms.size() <= id) s.rootGeoms.resize(id + 1);
    s.rootGeoms[id] = rec;
    s.movingInstances.push_back(std::move(mi));
  }

  void BuildInstances() {
    Scene &s = *scene_;
    for (const InstanceEntity &in : desc_.instances) {
      if (in.object < 0 || size_t(in.object) >= desc_.objects.size()) continue;  // parser warned
      ObjectScene &os = s.objects[size_t(in.object)];
      if (!os.scene) {
        os.scene = NewScene();
        for (int sh : desc_.objects[size_t(in.object)].shapes) {
          const ShapeEntity &se = desc_.shapes[size_t(sh)];
          if (se.objectToWorld.IsAnimated())
            ctx_->Warning(se.span, "animated transform of a shape inside ObjectBegin/ObjectEnd is not supported "
                                   "(animate the ObjectInstance instead); using the start transform");
          AddShape(sh, se.objectToWorld.start, os.scene, &os.geoms, "area lights not supported with object instancing; the shape does not emit");
        }
        rtcCommitScene(os.scene);
      }
      if (os.geoms.empty()) continue;
      if (in.instanceToWorld.IsAnimated()) {
        AddMovingInstance(in.object, in.instanceToWorld);
        continue;
      }
      RTCGeometry g = rtcNewGeometry(s.device, RTC_GEOMETRY_TYPE_INSTANCE);
      rtcSetGeometryInstancedScene(g, os.scene);
      const Matrix4 &m = in.instanceToWorld.start.Matrix();
      float xfm[12] = {m.m[0][0], m.m[1][0], m.m[2][0], m.m[0][1], m.m[1][1], m.m[2][1],
                       m.m[0][2], m.m[1][2], m.m[2][2], m.m[0][3], m.m[1][3], m.m[2][3]};
      rtcSetGeometryTransform(g, 0, RTC_FORMAT_FLOAT3X4_COLUMN_MAJOR, xfm);
      rtcCommitGeometry(g);
      unsigned id = rtcAttachGeometry(s.root, g);
      rtcReleaseGeometry(g);
      GeometryRecord rec;
      rec.kind = GeometryRecord::Kind::Instance;
      rec.object = in.object;
      rec.instanceToWorld = in.instanceToWorld.start;
      rec.worldToInstance = Inverse(in.instanceToWorld.start);
      if (s.rootGeoms.size() <= id) s.rootGeoms.resize(id + 1);
      s.rootGeoms[id] = rec;
    }
  }

  void BuildLights() {
    Scene &s = *scene_;
    for (size_t i = 0; i < desc_.lights.size(); ++i) {
      const LightEntity &le = desc_.lights[i];
      if (le.isArea) {
        if (le.shapes.empty()) le.params.MarkAllUsed();  // AreaLightSource with no shape after it
        continue;
      }
      if (le.object >= 0) {
        ctx_->Warning(le.span, "lights inside ObjectBegin/ObjectEnd are not supported; ignoring it");
        le.params.MarkAllUsed();
        continue;
      }
      const LightFactory *f = LightRegistry::Instance().Find(le.type);
      if (!f) {
        ctx_->Warning(le.span, "light \"" + le.type + "\" unknown or not supported yet; ignoring it");
        le.params.MarkAllUsed();
        continue;
      }
      if (le.lightToWorld.IsAnimated())
        ctx_->Warning(le.span, "animated light transforms are not supported; using the start transform");
      float scale = LightScale(int(i));
      TextureParams tp(le.params, *ctx_, le.span);
      std::shared_ptr<Light> l = (*f)(le, tp, scale);
      if (!l || scale == 0) continue;
      l->group = lightToGroup_[i];
      l->descIndex = int(i);
      l->medium = LookupMedium(le.outsideMedium);
      s.lights.push_back(l);
    }
  }

  void ReportUnused() {
    WarnUnusedParameters(desc_.camera.params, *ctx_);
    WarnUnusedParameters(desc_.sampler.params, *ctx_);
    WarnUnusedParameters(desc_.film.params, *ctx_);
    WarnUnusedParameters(desc_.filter.params, *ctx_);
    for (auto &t : desc_.textures) WarnUnusedParameters(t.params, *ctx_);
    for (size_t i = 0; i < desc_.materials.size(); ++i)
      if (i < ctx_->materialBuilt.size() && ctx_->materialBuilt[i]) WarnUnusedParameters(desc_.materials[i].params, *ctx_);
    for (auto &sh : desc_.shapes)
      if (sh.object < 0 || objectUsed(sh.object)) WarnUnusedParameters(sh.params, *ctx_);
    for (auto &l : desc_.lights) WarnUnusedParameters(l.params, *ctx_);
  }
  bool objectUsed(int o) const {
    return size_t(o) < scene_->objects.size() && scene_->objects[size_t(o)].scene != nullptr;
  }

 public:
  int samplerSppOverride = -1;
  uint64_t samplerSeed = 0;

 private:
  const SceneDescription &desc_;
  const BuildOptions &opts_;
  std::unique_ptr<Scene> scene_;
  SceneBuildContext *ctx_ = nullptr;
  std::vector<int> lightToGroup_;
  std::set<const LightEntity *> warnedLights_;
  std::map<std::string, const Medium *> mediaByName_;
  // Per-triangle frames cached so far (TriangleMesh::CacheFrames).
  size_t frameCacheBytes_ = 0;
};

}  // namespace

std::unique_ptr<Scene> BuildScene(const SceneDescription &desc, const BuildOptions &options) {
  Builder b(desc, options);
  b.samplerSppOverride = options.sppOverride;
  b.samplerSeed = options.seed;
  return b.Build();
}

}  // namespace lsc
