#include "integrator/light_bvh.h"

#include <algorithm>
#include <cfloat>
#include <cmath>

#include "math/warp.h"

namespace lsc {
namespace {

float SafeAcos(float c) { return std::acos(Clamp(c, -1.f, 1.f)); }
float SinFromCos(float c) { return std::sqrt(std::max(0.f, 1 - c * c)); }

// cos and sin of max(0, a - b) from the cosines and sines of angles a, b in [0, pi].
inline void CosSinOfDifference(float cosA, float sinA, float cosB, float sinB, float *cosD, float *sinD) {
  if (cosA >= cosB) {  // a <= b
    *cosD = 1;
    *sinD = 0;
  } else {
    *cosD = cosA * cosB + sinA * sinB;
    *sinD = sinA * cosB - cosA * sinB;
  }
}

// The smallest cone (axis, half-angle) holding the normal cones of a and b,
// with the larger emission spread. Rounding in the rotation could leave a
// normal a hair outside, so a merged cone is widened by 1e-4 rad: a bound
// that is too tight would give a contributing light probability zero.
void UnionCone(const LightBounds &a, const LightBounds &b, LightBounds *out) {
  out->cosThetaE = std::min(a.cosThetaE, b.cosThetaE);
  out->twoSided = a.twoSided || b.twoSided;
  float thetaA = SafeAcos(a.cosThetaO), thetaB = SafeAcos(b.cosThetaO);
  auto full = [&] {
    out->w = a.w;
    out->cosThetaO = -1;
  };
  if (a.cosThetaO <= -1 || b.cosThetaO <= -1) return full();
  float thetaD = SafeAcos(Dot(a.w, b.w));
  if (std::min(thetaD + thetaB, Pi) <= thetaA) {  // b inside a
    out->w = a.w;
    out->cosThetaO = a.cosThetaO;
    return;
  }
  if (std::min(thetaD + thetaA, Pi) <= thetaB) {  // a inside b
    out->w = b.w;
    out->cosThetaO = b.cosThetaO;
    return;
  }
  float thetaO = (thetaA + thetaD + thetaB) / 2 + 1e-4f;
  if (thetaO >= Pi) return full();
  Vec3f k = Cross(a.w, b.w);
  if (!(LengthSquared(k) > 1e-12f)) return full();  // opposite axes: no unique rotation
  k = Normalize(k);
  float rot = thetaO - 1e-4f - thetaA;  // rotate a's axis towards b's
  Vec3f w = a.w * std::cos(rot) + Cross(k, a.w) * std::sin(rot);
  out->w = Normalize(w);
  out->cosThetaO = std::cos(thetaO);
}

LightBounds Union(const LightBounds &a, const LightBounds &b) {
  LightBounds r;
  r.bounds = a.bounds;
  r.bounds.Expand(b.bounds);
  r.intensity = a.intensity + b.intensity;
  UnionCone(a, b, &r);
  return r;
}

// Conty & Kulla's orientation measure of a cone with spread: the solid
// angle it emits into, weighted by the cosine falloff past thetaO.
float OrientationMeasure(const LightBounds &b) {
  float thetaO = SafeAcos(b.cosThetaO), thetaE = SafeAcos(b.cosThetaE);
  float thetaW = std::min(thetaO + thetaE, Pi);
  float sinO = std::sin(thetaO);
  return 2 * Pi * (1 - b.cosThetaO) +
         Pi / 2 * (2 * thetaW * sinO - std::cos(thetaO - 2 * thetaW) - 2 * thetaO * sinO + b.cosThetaO);
}

// Box size for the split cost; the squared diagonal keeps flat and line-shaped
// boxes (coplanar or collinear lights) from costing nothing.
float SizeMeasure(const Bounds3f &b) {
  if (b.Empty()) return 0;
  Vec3f d = b.Diagonal();
  return 2 * (d.x * d.y + d.y * d.z + d.z * d.x) + LengthSquared(d);
}

float SplitCost(const LightBounds &b) { return b.intensity * OrientationMeasure(b) * SizeMeasure(b.bounds); }

LightBVH::Node MakeNode(const LightBounds &b) {
  LightBVH::Node n;
  n.center = b.bounds.Center();
  n.half = b.bounds.Diagonal() * 0.5f;
  n.radius = Length(n.half);
  n.w = b.w;
  n.cosThetaO = b.cosThetaO;
  n.sinThetaO = SinFromCos(b.cosThetaO);
  float thetaOE = SafeAcos(b.cosThetaO) + SafeAcos(b.cosThetaE);
  n.cosThetaOE = thetaOE >= Pi ? -1.f : std::cos(thetaOE);
  n.cosThetaE = b.cosThetaE;
  n.intensity = b.intensity;
  n.bits = b.twoSided ? LightBVH::kTwoSided : 0;
  return n;
}

}  // namespace

float LightBVH::Importance(const Node &node, const Query &q) {
  if (!(node.intensity > 0)) return 0;
  Vec3f toP = q.p - node.center;
  float dist2 = LengthSquared(toP), r2 = node.radius * node.radius, dist = std::sqrt(dist2);
  // Exact plane tests below keep a tolerance relative to the coordinates:
  // a point that rounding put level with a plane may be a hair on the lit
  // side, where its light is tiny but not zero.
  Vec3f ac = Abs(node.center);
  const float tol = 1e-5f * (q.scale + std::max(ac.x, std::max(ac.y, ac.z)) + node.radius);
  if (q.hasHorizon) {
    // Receiver: the box entirely below the tangent plane (every q with
    // Dot(h, q - p) <= 0) sends nothing that a reflecting BSDF returns.
    const Vec3f &h = q.horizon;
    float reach = std::abs(h.x) * node.half.x + std::abs(h.y) * node.half.y + std::abs(h.z) * node.half.z;
    if (-Dot(h, toP) + reach < -tol) return 0;
  }
  if (node.radius == 0 && dist2 > 0) {
    // A point (point and spot lights: most of a cluster's leaves): the
    // bounds below with a sphere of radius 0, less the work. The emitter's
    // box test is left out: the cone test is exact for a point and rejects
    // every direction it would.
    float invDist = 1 / dist;
    Vec3f wi = toP * invDist;
    float cosP = 1;
    if (node.cosThetaO > -1) {
      float cosW = Dot(node.w, wi);
      if (node.TwoSided()) cosW = std::abs(cosW);
      if (cosW < node.cosThetaO) cosP = cosW * node.cosThetaO + SinFromCos(cosW) * node.sinThetaO;
      if (cosP < node.cosThetaE) return 0;
    }
    float imp = node.intensity * std::max(cosP, 0.f) * (invDist * invDist);
    if (q.hasN) imp *= std::min(std::abs(Dot(q.n, wi)), 1.f);
    return std::min(imp, FLT_MAX);
  }
  if (!node.TwoSided()) {
    // Emitter, with the box instead of its bounding sphere: nothing reaches
    // p when every v = p - q (q in the box) is at least thetaO + thetaE from
    // w (then at least thetaE from every normal in the cone), i.e.
    // Dot(w, v) <= C |v| with C = cos(thetaO + thetaE). That holds when
    // Dot(w, p - c) + (the box's reach along w) + max(0, -C) (|p - c| + r)
    // <= 0 (for C >= 0 the stronger Dot(w, v) <= 0). For one normal (a
    // triangle, parallel one-sided lights: thetaO = 0, thetaE = pi/2) it is
    // "p behind every point of the box"; a point light (C = -1) never
    // passes it. Sharper than the sphere's angle below near the lights,
    // where that keeps everything.
    const Vec3f &w = node.w;
    float reach = std::abs(w.x) * node.half.x + std::abs(w.y) * node.half.y + std::abs(w.z) * node.half.z;
    float spread = std::max(0.f, -node.cosThetaOE) * (dist + node.radius);
    if (Dot(w, toP) + reach + spread < -tol) return 0;
  }
  if (dist2 <= r2) {
    // p inside the bounding sphere: every direction is possible, no
    // orientation bound, and the distance is at most the sphere's size.
    return std::min(node.intensity / std::max(r2, 1e-20f), FLT_MAX);
  }
  float invDist = 1 / dist;
  Vec3f wi = toP * invDist;  // from the lights to p
  // Angular radius of the bounding sphere seen from p.
  float sinB = node.radius * invDist, cosB = std::sqrt(std::max(0.f, 1 - sinB * sinB));
  // Emitter: angle from the cone axis to wi, less the cone and the sphere.
  float cosW = Dot(node.w, wi);
  if (node.TwoSided()) cosW = std::abs(cosW);
  float sinW = SinFromCos(cosW);
  float cosX, sinX, cosP, sinP;
  CosSinOfDifference(cosW, sinW, node.cosThetaO, node.sinThetaO, &cosX, &sinX);
  CosSinOfDifference(cosX, sinX, cosB, sinB, &cosP, &sinP);
  if (cosP < node.cosThetaE) return 0;  // beyond the spread: nothing reaches p
  float imp = node.intensity * std::max(cosP, 0.f) * (invDist * invDist);
  if (q.hasN) {
    // Receiver: |cos| between n and the direction to the lights, widened by
    // the sphere's angular radius.
    float cosI = std::min(std::abs(Dot(q.n, wi)), 1.f);
    float cosIp, sinIp;
    CosSinOfDifference(cosI, SinFromCos(cosI), cosB, sinB, &cosIp, &sinIp);
    imp *= cosIp;
  }
  return std::min(imp, FLT_MAX);
}

LightBVH::LightBVH(const std::vector<std::shared_ptr<Light>> &lights) {
  std::vector<Prim> prims;
  double intensitySum = 0;
  int positive = 0;
  for (size_t i = 0; i < lights.size(); ++i) {
    const Light *l = lights[i].get();
    if (l->Power().IsBlack()) continue;  // emits nothing anywhere: never chosen
    LightBounds b;
    bool bounded = l->Bounds(&b);
    // A light without a usable position is sampled as the unbounded ones are.
    if (!bounded || b.bounds.Empty() ||
        !std::isfinite(b.bounds.pMin.x + b.bounds.pMin.y + b.bounds.pMin.z + b.bounds.pMax.x + b.bounds.pMax.y +
                       b.bounds.pMax.z)) {
      where_[l] = -1 - int(unbounded_.size());
      unbounded_.push_back(l);
      unboundedIndex_.push_back(int(i));
      continue;
    }
    if (b.intensity > 0 && std::isfinite(b.intensity)) {
      intensitySum += b.intensity;
      ++positive;
    }
    prims.push_back({b, l, int(i)});
  }
  // A light whose luminance is not positive (a spectrum with negative parts)
  // may still light something: it keeps a small share instead of none.
  float floor = positive > 0 ? float(1e-3 * intensitySum / positive) : 1.f;
  for (Prim &pr : prims)
    if (!(pr.b.intensity > 0) || !std::isfinite(pr.b.intensity)) pr.b.intensity = floor;
  // The unbounded lights' share and their choice among themselves: by
  // power, as the "power" strategy weighs every light (their I / d^2 has no
  // meaning). pbrt-v4 gives them n / (n + 1) by count, which hands half the
  // samples to a dim sky in a room full of lamps.
  double unboundedPower = 0, boundedPower = 0;
  std::vector<double> up;
  for (const Light *l : unbounded_) {
    up.push_back(std::max(0.0, double(l->Power().Luminance())));
    unboundedPower += up.back();
  }
  for (const Prim &pr : prims) boundedPower += std::max(0.0, double(pr.light->Power().Luminance()));
  for (double &w : up)  // a non-positive luminance (not black) keeps a small share
    if (!(w > 0)) w = unboundedPower > 0 ? 1e-3 * unboundedPower / double(up.size()) : 1.0;
  unboundedPower = 0;
  for (double w : up) unboundedPower += w;
  if (!unbounded_.empty()) {
    double acc = 0;
    for (size_t k = 0; k < up.size(); ++k) {
      acc += up[k] / unboundedPower;
      unboundedCdf_.push_back(float(acc));
    }
    unboundedCdf_.back() = 1;
    if (prims.empty()) pUnbounded_ = 1;
    else if (unboundedPower > 0 && boundedPower > 0)
      pUnbounded_ = float(unboundedPower / (unboundedPower + boundedPower));
    else pUnbounded_ = float(unbounded_.size()) / float(unbounded_.size() + prims.size());
    // Both sides keep a share (a light that can contribute must have pmf > 0).
    if (!prims.empty()) pUnbounded_ = Clamp(pUnbounded_, 1e-3f, 1 - 1e-3f);
  }
  if (prims.empty()) return;
  nodes_.reserve(2 * prims.size() - 1);
  parent_.reserve(2 * prims.size() - 1);
  leafLights_.reserve(prims.size());
  leafNodes_.reserve(prims.size());
  clusterOf_.reserve(prims.size());
  nodes_.emplace_back();
  parent_.push_back(-1);
  Build(prims, 0, int(prims.size()), 0);
}

void LightBVH::Build(std::vector<Prim> &prims, int begin, int end, int nodeIndex) {
  LightBounds all = prims[size_t(begin)].b;
  for (int i = begin + 1; i < end; ++i) all = Union(all, prims[size_t(i)].b);
  Node node = MakeNode(all);
  if (end - begin <= kClusterSize) {
    // A cluster: its lights become leaves in a row (see Weight).
    const int first = int(leafLights_.size());
    for (int i = begin; i < end; ++i) {
      const Prim &pr = prims[size_t(i)];
      Node leaf = MakeNode(pr.b);
      leaf.bits |= uint32_t(leafLights_.size()) << kIndexShift | kLeaf;
      where_[pr.light] = int(leafLights_.size());
      leafNodes_.push_back(leaf);
      leafLights_.push_back(pr.light);
      leafIndex_.push_back(pr.index);
      clusterOf_.push_back(nodeIndex);
    }
    node.bits |= uint32_t(first) << kIndexShift | uint32_t(end - begin - 1) << 3 | kCluster;
    nodes_[size_t(nodeIndex)] = node;
    return;
  }
  // Binned split over the centroids minimising the summed cost of the two
  // sides (intensity x orientation measure x size, Conty & Kulla's SAOH).
  Bounds3f cb;
  for (int i = begin; i < end; ++i) cb.Expand(prims[size_t(i)].b.bounds.Center());
  constexpr int kBuckets = 12;
  float bestCost = INFINITY;
  int bestAxis = -1, bestBucket = -1;
  Vec3f ext = cb.Diagonal();
  auto bucketOf = [&](const Prim &pr, int axis) {
    float o = (pr.b.bounds.Center()[axis] - cb.pMin[axis]) / ext[axis];
    return Clamp(int(o * kBuckets), 0, kBuckets - 1);
  };
  for (int axis = 0; axis < 3; ++axis) {
    if (!(ext[axis] > 0)) continue;
    LightBounds bucket[kBuckets];
    bool used[kBuckets] = {};
    for (int i = begin; i < end; ++i) {
      const Prim &pr = prims[size_t(i)];
      int k = bucketOf(pr, axis);
      bucket[k] = used[k] ? Union(bucket[k], pr.b) : pr.b;
      used[k] = true;
    }
    // Suffix unions so every split is scored in O(buckets).
    LightBounds above[kBuckets];
    bool aboveUsed[kBuckets] = {};
    for (int k = kBuckets - 1; k >= 0; --k) {
      bool next = k + 1 < kBuckets && aboveUsed[k + 1];
      if (used[k] && next) above[k] = Union(bucket[k], above[k + 1]);
      else if (used[k]) above[k] = bucket[k];
      else if (next) above[k] = above[k + 1];
      aboveUsed[k] = used[k] || next;
    }
    LightBounds below;
    bool belowUsed = false;
    for (int k = 0; k + 1 < kBuckets; ++k) {
      if (used[k]) {
        below = belowUsed ? Union(below, bucket[k]) : bucket[k];
        belowUsed = true;
      }
      if (!belowUsed || !aboveUsed[k + 1]) continue;
      float cost = SplitCost(below) + SplitCost(above[k + 1]);
      if (cost < bestCost) {
        bestCost = cost;
        bestAxis = axis;
        bestBucket = k;
      }
    }
  }
  int mid;
  if (bestAxis >= 0) {
    auto it = std::stable_partition(prims.begin() + begin, prims.begin() + end,
                                    [&](const Prim &pr) { return bucketOf(pr, bestAxis) <= bestBucket; });
    mid = int(it - prims.begin());
  } else {
    mid = (begin + end) / 2;  // all centroids coincide (stacked lights): halves
  }
  if (mid == begin || mid == end) mid = (begin + end) / 2;
  int first = int(nodes_.size());
  node.bits |= uint32_t(first) << kIndexShift;
  nodes_[size_t(nodeIndex)] = node;
  nodes_.emplace_back();
  nodes_.emplace_back();
  parent_.push_back(nodeIndex);
  parent_.push_back(nodeIndex);
  Build(prims, begin, mid, first);
  Build(prims, mid, end, first + 1);
}

double LightBVH::Weight(const Node &node, const Query &q, float *each) const {
  float bound = Importance(node, q);
  if (!node.Cluster() || !(bound > 0)) return bound;  // the union's zero holds for its lights
  if (node.ClusterSize() == 1) {                      // its bounds are its light's
    if (each) each[0] = bound;
    return bound;
  }
  const Node *leaf = &leafNodes_[size_t(node.Index())];
  const int count = node.ClusterSize();
  double sum = 0;
  for (int k = 0; k < count; ++k) {
    float v = Importance(leaf[k], q);
    if (each) each[k] = v;
    sum += v;
  }
  return sum;
}

int LightBVH::PickInCluster(const float *each, int count, double sum, double u) {
  const double target = u * sum;
  double acc = 0;
  int last = -1;
  for (int k = 0; k < count; ++k) {
    if (!(each[k] > 0)) continue;
    last = k;
    acc += each[k];
    if (target < acc) return k;
  }
  return last;  // rounding left target at the top: the last light with some importance
}

float LightBVH::UnboundedProbability() const { return pUnbounded_; }

int LightBVH::PickUnbounded(float u, float *share) const {
  // Few lights: a linear scan of the cumulative shares.
  size_t k = 0;
  while (k + 1 < unboundedCdf_.size() && u >= unboundedCdf_[k]) ++k;
  *share = UnboundedShare(k);
  return int(k);
}

float LightBVH::UnboundedShare(size_t k) const { return unboundedCdf_[k] - (k > 0 ? unboundedCdf_[k - 1] : 0.f); }

// Normals are used as unit vectors, or not at all.
static bool UnitOrNone(const Vec3f &n, Vec3f *out) {
  float l2 = LengthSquared(n);
  if (!(l2 > 0) || !std::isfinite(l2)) return false;
  *out = n / std::sqrt(l2);
  return true;
}

LightBVH::Query LightBVH::MakeQuery(const Vec3f &p, const Vec3f &n, const Vec3f &horizon) {
  Query q;
  q.p = p;
  q.hasN = UnitOrNone(n, &q.n);
  q.hasHorizon = UnitOrNone(horizon, &q.horizon);
  Vec3f ap = Abs(p);
  q.scale = std::max(ap.x, std::max(ap.y, ap.z));
  return q;
}

SampledLight LightBVH::Sample(const Vec3f &p, const Vec3f &n, float u, const Vec3f &horizon) const {
  const Query q = MakeQuery(p, n, horizon);
  float pInf = UnboundedProbability();
  if (u < pInf) {
    // The same u, rescaled, picks among the unbounded lights by power.
    float share;
    int k = PickUnbounded(std::min(u / pInf, OneMinusEpsilon), &share);
    return {unbounded_[size_t(k)], pInf * share, unboundedIndex_[size_t(k)]};
  }
  if (nodes_.empty()) return {};
  // Rescale in double: each level uses up about one bit of u.
  double uu = pInf > 0 ? std::min((double(u) - pInf) / (1.0 - pInf), 0x1.fffffffffffffp-1) : double(u);
  float each[2][kClusterSize];
  int side = 0;  // each[side] holds the current node's lights' importances when it is a cluster
  double weight = Weight(nodes_[0], q, each[0]);
  if (!(weight > 0)) return {};
  double pmf = 1 - double(pInf);
  int32_t at = 0;
  while (!nodes_[size_t(at)].Cluster()) {
    const Node &node = nodes_[size_t(at)];
    const Node *c = &nodes_[size_t(node.Index())];
    double i0 = Weight(c[0], q, each[0]), i1 = Weight(c[1], q, each[1]);
    if (!(i0 + i1 > 0)) return {};  // a looser parent bound let the walk in; nothing here can light p
    double p0 = i0 / (i0 + i1);
    if (uu < p0) {
      at = node.Index();
      side = 0;
      weight = i0;
      pmf *= p0;
      uu = std::min(uu / p0, 0x1.fffffffffffffp-1);
    } else {
      at = node.Index() + 1;
      side = 1;
      weight = i1;
      pmf *= 1 - p0;
      uu = std::min((uu - p0) / (1 - p0), 0x1.fffffffffffffp-1);
    }
  }
  const Node &cluster = nodes_[size_t(at)];
  int k = PickInCluster(each[side], cluster.ClusterSize(), weight, uu);
  if (k < 0) return {};
  size_t li = size_t(cluster.Index() + k);
  return {leafLights_[li], float(pmf * (double(each[side][k]) / weight)), leafIndex_[li]};
}

float LightBVH::Pmf(const Vec3f &p, const Vec3f &n, const Light &light, const Vec3f &horizon) const {
  const Query q = MakeQuery(p, n, horizon);
  auto it = where_.find(&light);
  if (it == where_.end()) return 0;
  float pInf = UnboundedProbability();
  if (it->second < 0) return pInf * UnboundedShare(size_t(-it->second - 1));
  const int li = it->second;
  int32_t at = clusterOf_[size_t(li)];
  const Node &cluster = nodes_[size_t(at)];
  float each[kClusterSize];
  double weight = Weight(cluster, q, each);
  if (!(weight > 0) || !(each[li - cluster.Index()] > 0)) return 0;
  // Up from the cluster, each step the probability Sample gave that branch
  // (the same expressions, so the two agree to rounding of the product);
  // `weight` is the weight of the node the walk came from, as Sample
  // computed it (the cluster's costs a pass over its lights).
  double pmf = (1 - double(pInf)) * (double(each[li - cluster.Index()]) / weight);
  for (int32_t up; (up = parent_[size_t(at)]) >= 0; at = up) {
    const Node &par = nodes_[size_t(up)];
    const bool first = at == par.Index();
    const Node &sibling = nodes_[size_t(first ? at + 1 : at - 1)];
    double iSibling = Weight(sibling, q, nullptr);
    double i0 = first ? weight : iSibling, i1 = first ? iSibling : weight;
    if (!(i0 + i1 > 0)) return 0;
    double p0 = i0 / (i0 + i1);
    pmf *= first ? p0 : 1 - p0;
    weight = Weight(par, q, nullptr);  // par is no cluster: its importance
  }
  // `weight` is the root's now: Sample chooses nothing when it is zero.
  return weight > 0 ? float(pmf) : 0.f;
}

float LightBVH::NoLightProbability(const Vec3f &p, const Vec3f &n, const Vec3f &horizon) const {
  const Query q = MakeQuery(p, n, horizon);
  float pInf = UnboundedProbability();
  if (nodes_.empty()) return unbounded_.empty() ? 1.f : 0.f;
  double pBounded = 1 - double(pInf);
  if (!(Weight(nodes_[0], q, nullptr) > 0)) return float(pBounded);
  double none = 0;
  std::vector<std::pair<int32_t, double>> stack{{0, pBounded}};
  while (!stack.empty()) {
    auto [at, prob] = stack.back();
    stack.pop_back();
    const Node &node = nodes_[size_t(at)];
    if (node.Cluster()) continue;  // entered with weight > 0: one of its lights is chosen
    const Node *c = &nodes_[size_t(node.Index())];
    double i0 = Weight(c[0], q, nullptr), i1 = Weight(c[1], q, nullptr);
    if (!(i0 + i1 > 0)) {
      none += prob;
      continue;
    }
    double p0 = i0 / (i0 + i1);
    if (p0 > 0) stack.push_back({node.Index(), prob * p0});
    if (p0 < 1) stack.push_back({node.Index() + 1, prob * (1 - p0)});
  }
  return float(none);
}

}  // namespace lsc
