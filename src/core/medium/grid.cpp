// GridDensityMedium ("heterogeneous"): sigma_a and sigma_s scaled by a
// density d(p) trilinearly interpolated from an nx*ny*nz grid (x fastest)
// spanning [p0, p1] in medium space (the CTM at MakeNamedMedium). As in
// pbrt-v3, sigma_t must be grey, distances are sampled by delta tracking and
// transmittance is estimated by ratio tracking. Unlike pbrt-v3, whose
// majorant is sigma_t * max(d) over the whole grid, the majorant is
// piecewise constant: the grid's cube is cut into up to 16^3 cells, each
// with the largest density it can see, and the trackers walk those cells
// (a 3D DDA). Empty space costs nothing and thin parts few steps; the
// estimators stay unbiased (only the tentative collisions change).
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "medium/medium.h"
#include "sampler/sampler.h"

namespace lsc {
namespace {

class GridDensityMedium : public Medium {
 public:
  GridDensityMedium(const Spectrum &sigma_a, const Spectrum &sigma_s, float g, int nx, int ny, int nz,
                    const Transform &mediumToWorld, std::vector<float> density)
      : sigma_a_(sigma_a), sigma_s_(sigma_s), phase_(g), nx_(nx), ny_(ny), nz_(nz),
        worldToMedium_(Inverse(mediumToWorld)), density_(std::move(density)) {
    sigma_t_ = (sigma_a + sigma_s)[0];
    float maxD = 0;
    for (float d : density_) maxD = std::max(maxD, d);
    attenuates_ = maxD > 0 && sigma_t_ > 0;
    BuildMajorants();
  }

  // Density at a point of the unit cube (grid coordinates in [0,1]^3).
  float Density(const Vec3f &p) const {
    Vec3f s(p.x * float(nx_) - .5f, p.y * float(ny_) - .5f, p.z * float(nz_) - .5f);
    int ix = int(std::floor(s.x)), iy = int(std::floor(s.y)), iz = int(std::floor(s.z));
    float fx = s.x - float(ix), fy = s.y - float(iy), fz = s.z - float(iz);
    // Inside, the eight samples are read without bounds tests (the tests
    // and their branches were most of the lookup); the same values either way.
    if (unsigned(ix) < unsigned(nx_ - 1) && unsigned(iy) < unsigned(ny_ - 1) && unsigned(iz) < unsigned(nz_ - 1)) {
      const size_t sy = size_t(nx_), sz = size_t(nx_) * size_t(ny_);
      const float *d = &density_[size_t(iz) * sz + size_t(iy) * sy + size_t(ix)];
      float d00 = Lerp(fx, d[0], d[1]), d10 = Lerp(fx, d[sy], d[sy + 1]);
      float d01 = Lerp(fx, d[sz], d[sz + 1]), d11 = Lerp(fx, d[sz + sy], d[sz + sy + 1]);
      return Lerp(fz, Lerp(fy, d00, d10), Lerp(fy, d01, d11));
    }
    auto D = [&](int x, int y, int z) {
      if (x < 0 || y < 0 || z < 0 || x >= nx_ || y >= ny_ || z >= nz_) return 0.f;
      return density_[(size_t(z) * size_t(ny_) + size_t(y)) * size_t(nx_) + size_t(x)];
    };
    float d00 = Lerp(fx, D(ix, iy, iz), D(ix + 1, iy, iz));
    float d10 = Lerp(fx, D(ix, iy + 1, iz), D(ix + 1, iy + 1, iz));
    float d01 = Lerp(fx, D(ix, iy, iz + 1), D(ix + 1, iy, iz + 1));
    float d11 = Lerp(fx, D(ix, iy + 1, iz + 1), D(ix + 1, iy + 1, iz + 1));
    return Lerp(fz, Lerp(fy, d00, d10), Lerp(fy, d01, d11));
  }

  Spectrum Tr(const Ray &ray, Sampler &sampler) const override {
    float t0, t1;
    Ray mr;
    if (!Clip(ray, &mr, &t0, &t1)) return Spectrum(1.f);
    // Ratio tracking: each tentative collision multiplies Tr by the
    // probability that it is a null collision.
    float tr = 1;
    Track(mr, t0, t1, sampler, [&](float t, float invCellMax) {
      tr *= std::max(0.f, 1 - Density(mr(t)) * invCellMax);
      if (tr <= 0) return false;
      // Russian roulette once little light gets through, as pbrt-v3 does
      // (added there after the book): unbiased (a survivor is weighted by
      // 1 / (1 - q)), and a shadow ray deep in a dense cloud stops instead
      // of stepping on for almost nothing.
      if (tr < 0.1f) {
        const float q = std::max(0.05f, 1 - tr);
        if (sampler.Get1D() < q) {
          tr = 0;
          return false;
        }
        tr /= 1 - q;
      }
      return true;
    });
    return Spectrum(tr);
  }

  Spectrum Sample(const Ray &ray, Sampler &sampler, MediumInteraction *mi) const override {
    float t0, t1;
    Ray mr;
    if (!Clip(ray, &mr, &t0, &t1)) return Spectrum(1.f);
    // Delta tracking: a tentative collision is a real one with probability
    // d(p) / (the cell's max d). The estimator's weight is then
    // sigma_s / sigma_t at a real collision and 1 when the ray gets through.
    bool scattered = false;
    Track(mr, t0, t1, sampler, [&](float t, float invCellMax) {
      if (!(Density(mr(t)) * invCellMax > sampler.Get1D())) return true;
      Vec3f d = Normalize(ray.d);
      mi->Set(ray.o + d * t, -ray.d, ray.time, this, &phase_);
      scattered = true;
      return false;
    });
    return scattered ? sigma_s_ / sigma_t_ : Spectrum(1.f);
  }

 private:
  static constexpr int kMajorantCells = 16;  // per axis, at most (pbrt-v4's grid is 16^3 too)

  // Each majorant cell's largest density sample among those the trilinear
  // lookup reads anywhere in the cell, and one more on every side, so that a
  // point that rounds across a cell face is still bounded by its cell.
  void BuildMajorants() {
    const int n[3] = {nx_, ny_, nz_};
    int lo[3][kMajorantCells], hi[3][kMajorantCells];
    for (int a = 0; a < 3; ++a) {
      cells_[a] = std::min(kMajorantCells, n[a]);
      for (int c = 0; c < cells_[a]; ++c) {
        // Samples i and i + 1 serve the points with i <= x n - 1/2 < i + 1.
        float x0 = float(c) / float(cells_[a]), x1 = float(c + 1) / float(cells_[a]);
        lo[a][c] = std::max(0, int(std::floor(x0 * float(n[a]) - .5f)) - 1);
        hi[a][c] = std::min(n[a] - 1, int(std::floor(x1 * float(n[a]) - .5f)) + 2);
      }
    }
    majorant_.assign(size_t(cells_[0]) * size_t(cells_[1]) * size_t(cells_[2]), 0.f);
    for (int cz = 0; cz < cells_[2]; ++cz)
      for (int cy = 0; cy < cells_[1]; ++cy)
        for (int cx = 0; cx < cells_[0]; ++cx) {
          float m = 0;
          for (int z = lo[2][cz]; z <= hi[2][cz]; ++z)
            for (int y = lo[1][cy]; y <= hi[1][cy]; ++y) {
              const float *row = &density_[(size_t(z) * size_t(ny_) + size_t(y)) * size_t(nx_)];
              for (int x = lo[0][cx]; x <= hi[0][cx]; ++x) m = std::max(m, row[x]);
            }
          majorant_[(size_t(cz) * size_t(cells_[1]) + size_t(cy)) * size_t(cells_[0]) + size_t(cx)] = m;
        }
  }

  // Tentative collisions along mr over [t0, t1]: the cells the ray crosses
  // in order (3D DDA), each with the rate sigma_t * (its max d). One
  // exponential optical depth per collision, spent across cells (regular
  // tracking): a cell crossed without a collision costs no random number,
  // and cells without density consume none of it. collide(t, 1 / cell's
  // max d) returns false to stop.
  template <typename Collide>
  void Track(const Ray &mr, float t0, float t1, Sampler &sampler, Collide collide) const {
    const Vec3f p = mr(t0);
    int c[3], step[3];
    float tNext[3], tDelta[3];
    for (int a = 0; a < 3; ++a) {
      const float res = float(cells_[a]);
      c[a] = Clamp(int(p[a] * res), 0, cells_[a] - 1);
      const float d = mr.d[a];
      if (d > 0) {
        step[a] = 1;
        tNext[a] = t0 + (float(c[a] + 1) / res - p[a]) / d;
        tDelta[a] = 1 / (res * d);
      } else if (d < 0) {
        step[a] = -1;
        tNext[a] = t0 + (float(c[a]) / res - p[a]) / d;
        tDelta[a] = -1 / (res * d);
      } else {
        step[a] = 0;
        tNext[a] = tDelta[a] = INFINITY;
      }
    }
    float t = t0;
    float tau = -std::log(1 - sampler.Get1D());  // optical depth to the next collision
    for (;;) {
      const int a = tNext[0] < tNext[1] ? (tNext[0] < tNext[2] ? 0 : 2) : (tNext[1] < tNext[2] ? 1 : 2);
      const float tExit = std::min(tNext[a], t1);
      const float m = majorant_[(size_t(c[2]) * size_t(cells_[1]) + size_t(c[1])) * size_t(cells_[0]) + size_t(c[0])];
      if (m > 0) {
        const float rate = sigma_t_ * m, invRate = 1 / rate, invM = 1 / m;
        for (;;) {
          const float tc = t + tau * invRate;
          if (tc >= tExit) {
            tau = std::max(0.f, tau - (tExit - t) * rate);
            break;
          }
          t = tc;
          if (!collide(t, invM)) return;
          tau = -std::log(1 - sampler.Get1D());
        }
      }
      if (tExit >= t1) return;
      t = tExit;
      c[a] += step[a];
      if (c[a] < 0 || c[a] >= cells_[a]) return;
      tNext[a] += tDelta[a];
    }
  }

  // The ray with unit world direction mapped to medium space (so its t is
  // world distance) and clipped to the grid's unit cube: [*t0, *t1].
  bool Clip(const Ray &ray, Ray *mr, float *t0, float *t1) const {
    if (!attenuates_) return false;  // no density or no attenuation: nothing to track
    float len = Length(ray.d);
    if (len == 0) return false;
    Ray unit(ray.o, ray.d / len, ray.tMax * len, ray.time);
    *mr = worldToMedium_.ApplyRay(unit);
    float tNear = 0, tFar = unit.tMax;
    for (int i = 0; i < 3; ++i) {
      float inv = 1 / mr->d[i];
      float tn = (0 - mr->o[i]) * inv, tf = (1 - mr->o[i]) * inv;
      if (tn > tf) std::swap(tn, tf);
      if (std::isnan(tn) || std::isnan(tf)) {  // parallel and on a slab plane
        if (mr->o[i] < 0 || mr->o[i] > 1) return false;
        continue;
      }
      tNear = std::max(tNear, tn);
      tFar = std::min(tFar, tf);
      if (tNear > tFar) return false;
    }
    *t0 = tNear;
    *t1 = tFar;
    return true;
  }

  Spectrum sigma_a_, sigma_s_;
  float sigma_t_ = 0;
  bool attenuates_ = false;  // some density and sigma_t > 0
  int cells_[3] = {1, 1, 1};
  std::vector<float> majorant_;  // max density per cell, x fastest
  HenyeyGreenstein phase_;
  int nx_, ny_, nz_;
  Transform worldToMedium_;
  std::vector<float> density_;
};

std::shared_ptr<Medium> CreateGrid(const MediumEntity &m, const TextureParams &tp) {
  Spectrum sig_a, sig_s;
  float g;
  if (!ReadMediumCoefficients(m, tp, &sig_a, &sig_s, &g)) return nullptr;
  std::vector<float> data = m.params.GetFloats("density");
  int nx = tp.GetInt("nx", 1), ny = tp.GetInt("ny", 1), nz = tp.GetInt("nz", 1);
  Vec3f p0 = m.params.GetPoint3("p0", Vec3f(0, 0, 0)), p1 = m.params.GetPoint3("p1", Vec3f(1, 1, 1));
  const Param *dp = m.params.FindAnyType("density");
  const SourceSpan &where = dp ? dp->span : m.span;
  if (data.empty()) {
    tp.ctx.Error(where, "medium \"" + m.name + "\": no \"density\" values provided for heterogeneous medium; "
                 "the medium is vacuum");
    return nullptr;
  }
  if (nx <= 0 || ny <= 0 || nz <= 0) {
    tp.ctx.Error(m.span, "medium \"" + m.name + "\": nx, ny, nz must be positive; the medium is vacuum");
    return nullptr;
  }
  // 64-bit (2000^3 = 8e9 is more than an int), and exact in double up to
  // 2^53: a product that large never equals the number of values read.
  const double cells = double(nx) * double(ny) * double(nz);
  if (double(data.size()) != cells) {
    char expected[32];
    std::snprintf(expected, sizeof expected, cells < 9e15 ? "%.0f" : "%.4g", cells);
    tp.ctx.Error(where, "medium \"" + m.name + "\": GridDensityMedium has " + std::to_string(data.size()) +
                 " density values; expected nx*ny*nz = " + std::to_string(nx) + "*" + std::to_string(ny) + "*" +
                 std::to_string(nz) + " = " + expected + "; the medium is vacuum");
    return nullptr;
  }
  for (float &d : data)
    if (!(d >= 0) || std::isinf(d)) {
      tp.ctx.Error(where, "medium \"" + m.name + "\": density values must be finite and non-negative; "
                   "the medium is vacuum");
      return nullptr;
    }
  Spectrum st = sig_a + sig_s;
  if (st.r != st.g || st.r != st.b)
    tp.ctx.Warning(m.span, "medium \"" + m.name + "\": the heterogeneous medium needs a grey sigma_a + sigma_s "
                   "(pbrt-v3 too); using its first channel");
  Vec3f ext = p1 - p0;
  if (ext.x == 0 || ext.y == 0 || ext.z == 0) {
    tp.ctx.Error(m.span, "medium \"" + m.name + "\": p0 and p1 span an empty box; the medium is vacuum");
    return nullptr;
  }
  Transform dataToMedium = Translate(p0) * Scale(ext.x, ext.y, ext.z);
  return std::make_shared<GridDensityMedium>(sig_a, sig_s, g, nx, ny, nz, m.mediumToWorld * dataToMedium,
                                             std::move(data));
}

LSC_REGISTER_PLUGIN(MediumRegistry, "heterogeneous", CreateGrid);

}  // namespace
}  // namespace lsc
