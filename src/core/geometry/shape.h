// Shapes. Two kinds reach Embree:
//  * TriangleMesh: native Embree triangles (vertices already transformed to
//    the space of the Embree scene they live in, as pbrt-v3 does);
//  * AnalyticShape (sphere, disk, cylinder, ...): Embree USER geometry with
//    exact analytic intersection computed in double precision.
// Both expose per-primitive `Shape` objects for area-light sampling
// (Triangle wraps one triangle of a mesh).
//
// Adding a shape: write a factory with the ShapeFactory signature returning
// either a mesh (for tessellated shapes: loopsubdiv, heightfield, ...) or an
// AnalyticShape, and register it by name:
//   LSC_REGISTER_PLUGIN(ShapeRegistry, "sphere", CreateSphere);
#pragma once
#include <memory>
#include <vector>

#include "geometry/interaction.h"
#include "math/transform.h"
#include "texture/texture.h"
#include "util/registry.h"

namespace lsc {

// Transforms p with its error bound pError by t (pbrt-v3's Transform with error).
Vec3f TransformPoint(const Transform &t, const Vec3f &p, const Vec3f &pError, Vec3f *pErrorOut);
// Transforms a whole SurfaceInteraction (p with error, normals, derivatives).
void TransformInteraction(const Transform &t, SurfaceInteraction *si);

class Shape {
 public:
  Shape(bool reverseOrientation, bool transformSwapsHandedness)
      : reverseOrientation(reverseOrientation), transformSwapsHandedness(transformSwapsHandedness) {}
  virtual ~Shape() = default;
  virtual Bounds3f WorldBound() const = 0;
  virtual float Area() const = 0;
  // Uniform by area; *pdf w.r.t. area.
  virtual Interaction Sample(Vec2f u, float *pdf) const = 0;
  // A point as seen from ref; *pdf w.r.t. solid angle at ref.p.
  virtual Interaction Sample(const Interaction &ref, Vec2f u, float *pdf) const;
  // True when Sample(ref, u, pdf) is this class's: Sample(u, pdf), whose
  // point does not depend on ref, then ToSolidAngle.
  virtual bool SamplesByArea() const { return false; }
  // The second half of Sample(ref, u, pdf): *pdf, the area density of
  // intr, becomes its solid-angle density at ref (0 when intr is at ref);
  // *wi (when given and *pdf is not 0) Normalize(intr.p - ref.p).
  static void ToSolidAngle(const Interaction &ref, const Interaction &intr, float *pdf, Vec3f *wi = nullptr);
  // Solid-angle density of Sample(ref, ...) producing the point `onShape`
  // reached from ref along direction wi (onShape comes from the ray hit, so
  // no second intersection is needed).
  virtual float Pdf(const Interaction &ref, const Vec3f &wi, const Interaction &onShape) const;
  // False only when r (in world space, any tMax) cannot hit the shape, so
  // that tracing r through the scene cannot end on it; true when unsure.
  // A cheap test before a scene ray that only counts if it ends on the
  // shape (next-event estimation's BSDF-sampled ray towards an area light).
  virtual bool MayIntersect(const Ray &r) const {
    (void)r;
    return true;
  }

  const bool reverseOrientation, transformSwapsHandedness;
};

struct TriangleMesh {
  std::vector<Vec3f> p;       // in the space of the Embree scene holding the mesh
  std::vector<Vec3f> n, s;    // optional per-vertex normals / tangents (same space)
  std::vector<Vec2f> uv;      // optional
  std::vector<int> indices;   // 3 per triangle
  std::vector<int> faceIndices;
  bool reverseOrientation = false, transformSwapsHandedness = false;
  std::shared_ptr<FloatTexture> alphaMask, shadowAlphaMask;
  int NumTriangles() const { return int(indices.size() / 3); }
  // Fills si for triangle `tri` at barycentrics (b0, b1, b2) (pbrt-v3's Triangle::Intersect).
  void ComputeInteraction(int tri, float b0, float b1, float b2, const Vec3f &wo, float time,
                          SurfaceInteraction *si) const;

  // What ComputeInteraction derives from a triangle's vertices alone: its
  // uv parametrisation (dpdu, dpdv, with the fallback for degenerate uvs),
  // face normal (Normalize(Cross(p0 - p2, p1 - p2)), not yet flipped) and
  // the vertex normals' derivatives (zero without normals).
  // flat: the triangle's three vertex normals are equal and it has no
  // tangents, so its shading frame is the same at every point: cached as
  // well (sn, ss, ts = shading n, dpdu, dpdv; ng then the final normal).
  struct Frame {
    Vec3f dpdu, dpdv, ng, dndu, dndv;
    Vec3f sn, ss, ts;
    bool flat = false;
  };
  Frame ComputeFrame(int tri) const;
  // Computes every triangle's Frame once (100 bytes each), which
  // ComputeInteraction then reads instead of recomputing it per hit: the
  // same values, so the same images, except on flat triangles, whose
  // shading frame comes from their vertex normal instead of its
  // interpolation at the hit (b0 n + b1 n + b2 n, normalised: the same
  // vector to a rounding error). Empty: computed per hit.
  std::vector<Frame> frames;
  void CacheFrames();
  size_t FrameCacheBytes() const { return size_t(NumTriangles()) * sizeof(Frame); }
};

class Triangle : public Shape {
 public:
  Triangle(const TriangleMesh *mesh, int tri);
  Bounds3f WorldBound() const override;
  float Area() const override { return area_; }
  Interaction Sample(Vec2f u, float *pdf) const override;
  using Shape::Sample;
  bool SamplesByArea() const override { return true; }
  const TriangleMesh *mesh;
  int tri;

 private:
  // Triangles are made only for area lights, and next-event estimation
  // samples them at every path vertex: their vertices, face normal and area
  // are kept here (about 50 bytes) so that a sample reads one object instead
  // of the mesh's index and vertex arrays, and takes no square root.
  Vec3f p_[3];
  Vec3f faceNormal_;  // Normalize(Cross(p1 - p0, p2 - p0)), not yet flipped
  float area_ = 0;
};

class AnalyticShape : public Shape {
 public:
  AnalyticShape(const Transform &objectToWorld, bool reverseOrientation)
      : Shape(reverseOrientation, objectToWorld.SwapsHandedness()), objectToWorld(objectToWorld),
        worldToObject(Inverse(objectToWorld)) {}
  virtual Bounds3f ObjectBound() const = 0;
  Bounds3f WorldBound() const override { return objectToWorld.ApplyBounds(ObjectBound()); }
  // Closest hit with t in (tMin, r.tMax); r in the space of the Embree scene
  // holding the shape ("world" here).
  virtual bool Intersect(const Ray &r, float *tHit) const = 0;
  virtual void ComputeInteraction(const Ray &r, float tHit, SurfaceInteraction *si) const = 0;
  // The Embree primitives the shape is made of: one by default; a curve
  // gives each of its pieces, so that Embree's BVH culls them (pbrt-v3
  // makes each piece its own shape) instead of a loop over all of them per
  // ray. The calls taking a primitive see only that one.
  virtual int NumPrimitives() const { return 1; }
  virtual Bounds3f PrimitiveWorldBound(int) const { return WorldBound(); }
  virtual bool IntersectPrimitive(int, const Ray &r, float *tHit) const { return Intersect(r, tHit); }
  virtual void ComputePrimitiveInteraction(int, const Ray &r, float tHit, SurfaceInteraction *si) const {
    ComputeInteraction(r, tHit, si);
  }
  // The Embree callback's own test (AnalyticIntersect: IntersectPrimitive,
  // then t > tnear = 0) with tMax = infinity: a miss there is a miss for
  // every tMax Embree passes (the quadrics' tests only reject more hits as
  // tMax falls). Area lights are root-scene shapes, whose rays are the
  // world rays as given. Shapes of several primitives (curves) say true.
  bool MayIntersect(const Ray &r) const override {
    if (NumPrimitives() != 1) return true;
    float t;
    return IntersectPrimitive(0, Ray(r.o, r.d, INFINITY), &t) && t > 0;
  }

  Transform objectToWorld, worldToObject;
};

struct ShapeBuildResult {
  std::shared_ptr<TriangleMesh> mesh;        // tessellated shapes
  std::shared_ptr<AnalyticShape> analytic;   // quadrics
};
using ShapeFactory = ShapeBuildResult (*)(const Transform &objectToWorld, bool reverseOrientation,
                                          const TextureParams &tp);
using ShapeRegistry = Registry<ShapeFactory, struct ShapeTag>;

}  // namespace lsc
