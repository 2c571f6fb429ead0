// A many-light sampler: a bounding volume hierarchy over the scene's lights
// ("string lightsamplestrategy" "bvh"), after the light trees of Conty &
// Kulla 2018 (Cycles) and pbrt-v4's BVHLightSampler.
//
// Every node bounds its lights' positions (a box), their normals (a cone
// about an axis), how far their emission spreads from a normal, and their
// summed intensity. At a shading point p with normal n a node's importance
// is intensity / d^2 times two orientation factors, each the largest cosine
// any light in the node could have:
//   - emitter: the smallest angle between a normal in the cone and the
//     direction from a point in the box to p, minus the spread; zero past
//     the spread (the node can send nothing to p),
//   - receiver: |cos| between n and the direction to the box, widened by
//     the box's angular radius (|cos| because BSDFs also transmit).
// Exact zero tests on the box sharpen those near the lights: p behind every
// point of the box for every normal of the cone (emitter), and, for a
// reflecting surface, the box wholly below its tangent plane (receiver).
// Sampling walks down from the root, picking a child with probability
// proportional to its importance and rescaling the one random number for
// the next level; the probability of a light is the product along its path,
// which Pmf() recomputes from the leaf up. Lights without bounds (distant,
// infinite) get their share of the emitted power (Light::Power(), what the
// "power" strategy uses) and are chosen among themselves by power: their
// irradiance is not comparable with I / d^2.
//
// Unbiasedness: a light gets probability zero at p only when its own bounds
// (or a node's bounds, which contain them) say it emits nothing towards p,
// or its power is zero; every other light has pmf > 0.
//
// The hot loop reads a flat array of 64-byte nodes in which siblings are
// adjacent, and allocates nothing.
#pragma once
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "light/light.h"

namespace lsc {

struct SampledLight {
  const Light *light = nullptr;  // null: no light can contribute here (or there are none)
  float pmf = 0;                 // probability of having chosen it
  int index = -1;                // its index in the light list the sampler was built from
};

class LightBVH {
 public:
  explicit LightBVH(const std::vector<std::shared_ptr<Light>> &lights);

  // n: the surface's (shading) normal, or zero in a medium; u in [0, 1).
  // horizon: for a surface whose BSDF has no non-specular transmission, its
  // geometric normal on the side of wo (next-event estimation gets nothing
  // from below it, BSDF::f's reflect test), so lights entirely below its
  // tangent plane get probability 0; zero when light may come from anywhere.
  SampledLight Sample(const Vec3f &p, const Vec3f &n, float u, const Vec3f &horizon = Vec3f(0, 0, 0)) const;
  // The probability that Sample(p, n, ., horizon) returns `light`.
  float Pmf(const Vec3f &p, const Vec3f &n, const Light &light, const Vec3f &horizon = Vec3f(0, 0, 0)) const;
  // The probability that Sample(p, n, .) returns no light: 1 - the sum of
  // Pmf over the lights. The walk stops without a light where both
  // children of a node have zero importance at p although the node (whose
  // bounds are looser) had some; visits every node, for tests and reports.
  float NoLightProbability(const Vec3f &p, const Vec3f &n, const Vec3f &horizon = Vec3f(0, 0, 0)) const;

  int NumBounded() const { return int(leafLights_.size()); }
  int NumUnbounded() const { return int(unbounded_.size()); }
  int NumNodes() const { return int(nodes_.size()); }

  // 64 bytes: a sibling pair is two cache lines.
  struct alignas(64) Node {
    Vec3f center;  // of the bounding box
    float radius;  // half its diagonal (bounding sphere)
    Vec3f half;    // its half extent
    float sinThetaO;
    Vec3f w;          // normal cone axis
    float cosThetaO;  // normal cone half-angle
    float cosThetaE;  // emission spread beyond a normal
    float intensity;  // summed LightBounds::intensity
    uint32_t bits;    // index << 2 | flags; interior: first child (second = index + 1), leaf: light
    float cosThetaOE;  // cos(thetaO + thetaE), -1 when the sum is pi or more
    int Index() const { return int(bits >> 3); }
    bool Leaf() const { return bits & kLeaf; }
    bool TwoSided() const { return bits & kTwoSided; }
  };
  // kLeafPair: an interior node whose two children are leaves.
  static constexpr uint32_t kLeaf = 1, kTwoSided = 2, kLeafPair = 4;

 private:
  struct Prim {
    LightBounds b;
    const Light *light;
    int index;
  };
  // A shading point prepared once per call.
  struct Query {
    Vec3f p, n, horizon;
    float scale;  // largest |coordinate| of p, for rounding tolerances
    bool hasN, hasHorizon;
  };
  static Query MakeQuery(const Vec3f &p, const Vec3f &n, const Vec3f &horizon);
  // A node's importance at the query point (see the top of this file).
  static float Importance(const Node &node, const Query &q);
  // What the walk weighs a node by: its importance, but zero for a node
  // above two leaves when both leaves have none (the node's union cone and
  // box reach p where neither light does: two spots aimed apart). Without
  // this a walk could end there with no light (a "dead end").
  float WalkImportance(const Node &node, const Query &q) const;
  void Build(std::vector<Prim> &prims, int begin, int end, int nodeIndex);
  float UnboundedProbability() const;
  int PickUnbounded(float u, float *share) const;
  float UnboundedShare(size_t k) const;

  std::vector<Node> nodes_;                // nodes_[0] is the root (when any light is bounded)
  std::vector<int32_t> parent_;            // parent node of each node (-1 at the root)
  std::vector<const Light *> leafLights_;  // by leaf light index
  std::vector<int> leafIndex_;             // their indices in the constructor's list
  std::vector<const Light *> unbounded_;
  std::vector<int> unboundedIndex_;
  std::vector<float> unboundedCdf_;  // cumulative power shares of unbounded_
  float pUnbounded_ = 0;             // probability of choosing among unbounded_
  // Light -> leaf node (>= 0) or -1 - k for unbounded_[k]; absent: never sampled.
  std::unordered_map<const Light *, int> where_;
};

}  // namespace lsc
