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
// the next level, down to a cluster (a subtree of at most 8 lights), whose
// weight is the sum of its lights' own importances and in which a light is
// picked in proportion to its own; the probability of a light is the
// product along its path, which Pmf() recomputes from the cluster up. Lights without bounds (distant,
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
    // index << kIndexShift | (cluster size - 1) << 3 | flags; interior: its
    // first child (the second is index + 1), leaf: its light; a cluster's
    // lights are leaves Index() .. Index() + ClusterSize() - 1 of leafNodes_.
    uint32_t bits;
    float cosThetaOE;  // cos(thetaO + thetaE), -1 when the sum is pi or more
    int Index() const { return int(bits >> kIndexShift); }
    bool Leaf() const { return bits & kLeaf; }
    bool TwoSided() const { return bits & kTwoSided; }
    bool Cluster() const { return bits & kCluster; }
    int ClusterSize() const { return int((bits >> 3) & 15) + 1; }
  };
  // kCluster: a subtree of at most kClusterSize lights, the largest under
  // its parent (see Weight). 8 took the dead ends of balls_extra and
  // dragon_extra (fans of 5 and 6 spots) from 39 % and 36 % to 0; 4 left
  // 34 % and 36 %. Pairs everywhere but where spots are (8 there) cost less
  // time but more error: bench_light_sampler 80x60, 16 spp, 4 seeds, relMSE
  // balls_extra +42 %, dragon_extra +25 %, fish100 +7 %, corridor_extra -5 %
  // (and 10 % faster): a light's own importance beats its node's bounds.
  static constexpr uint32_t kLeaf = 1, kTwoSided = 2, kCluster = 4;
  static constexpr int kIndexShift = 7, kClusterSize = 8;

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
  // What the walk weighs a node by: its importance, except for a cluster
  // (a subtree of at most kClusterSize lights), which weighs the sum of its
  // lights' own importances and stores them in `each` (when not null). The
  // walk then picks a light of a cluster by those directly. A union's cone
  // and box reach points where none of its lights does (spots aimed apart,
  // converging from a row: a fan), and a walk that entered such a node
  // ended with no light (a "dead end"); a cluster weighs zero exactly when
  // all its lights do, so dead ends are left only above clusters.
  double Weight(const Node &node, const Query &q, float *each) const;
  void Build(std::vector<Prim> &prims, int begin, int end, int nodeIndex);
  // The index of the light Sample picks in a cluster from its lights'
  // importances `each` (summing to `sum` > 0) and u in [0, 1).
  static int PickInCluster(const float *each, int count, double sum, double u);
  float UnboundedProbability() const;
  int PickUnbounded(float u, float *share) const;
  float UnboundedShare(size_t k) const;

  std::vector<Node> nodes_;                // nodes_[0] is the root (when any light is bounded)
  std::vector<int32_t> parent_;            // parent node of each node (-1 at the root)
  std::vector<const Light *> leafLights_;  // by leaf light index
  std::vector<Node> leafNodes_;            // the leaves' nodes by leaf light index (clusters read them in a row)
  std::vector<int32_t> clusterOf_;         // the cluster node holding each leaf light
  std::vector<int> leafIndex_;             // their indices in the constructor's list
  std::vector<const Light *> unbounded_;
  std::vector<int> unboundedIndex_;
  std::vector<float> unboundedCdf_;  // cumulative power shares of unbounded_
  float pUnbounded_ = 0;             // probability of choosing among unbounded_
  // Light -> leaf light index (>= 0) or -1 - k for unbounded_[k]; absent: never sampled.
  std::unordered_map<const Light *, int> where_;
};

}  // namespace lsc
