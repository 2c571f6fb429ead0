// pbrt-v3's "heightfield" shape: nu x nv heights "Pz" over the unit square
// (object space), triangulated as pbrt-v3 does (two triangles per cell, split
// along the (x,y)-(x+1,y+1) diagonal) with uv = (x, y) and no normals.
#include "geometry/shape.h"
#include "geometry/tessellation.h"

namespace lsc {

bool TessellateHeightfield(int nu, int nv, const std::vector<float> &Pz, std::vector<Vec3f> *pOut,
                           std::vector<Vec2f> *uvOut, std::vector<int> *indicesOut, std::string *error) {
  if (nu < 2 || nv < 2) {
    *error = "heightfield needs \"nu\" and \"nv\" >= 2 (got " + std::to_string(nu) + " x " + std::to_string(nv) + ")";
    return false;
  }
  if (int64_t(nu) * int64_t(nv) > (int64_t(1) << 26)) {
    *error = "heightfield of " + std::to_string(nu) + " x " + std::to_string(nv) + " samples is too large";
    return false;
  }
  if (Pz.size() != size_t(nu) * size_t(nv)) {
    *error = "heightfield expects nu * nv = " + std::to_string(size_t(nu) * size_t(nv)) + " \"Pz\" values, got " +
             std::to_string(Pz.size());
    return false;
  }
  pOut->clear();
  uvOut->clear();
  indicesOut->clear();
  pOut->reserve(Pz.size());
  uvOut->reserve(Pz.size());
  for (int y = 0; y < nv; ++y)
    for (int x = 0; x < nu; ++x) {
      float fx = float(x) / float(nu - 1), fy = float(y) / float(nv - 1);
      pOut->emplace_back(fx, fy, Pz[size_t(y) * size_t(nu) + size_t(x)]);
      uvOut->emplace_back(fx, fy);
    }
  indicesOut->reserve(size_t(6) * size_t(nu - 1) * size_t(nv - 1));
  auto vert = [nu](int x, int y) { return x + y * nu; };
  for (int y = 0; y < nv - 1; ++y)
    for (int x = 0; x < nu - 1; ++x) {
      for (int i : {vert(x, y), vert(x + 1, y), vert(x + 1, y + 1)}) indicesOut->push_back(i);
      for (int i : {vert(x, y), vert(x + 1, y + 1), vert(x, y + 1)}) indicesOut->push_back(i);
    }
  return true;
}

namespace {

ShapeBuildResult CreateHeightfield(const Transform &o2w, bool reverseOrientation, const TextureParams &tp) {
  int nu = tp.GetInt("nu", -1), nv = tp.GetInt("nv", -1);
  std::vector<float> Pz = tp.params.GetFloats("Pz");
  auto mesh = std::make_shared<TriangleMesh>();
  std::vector<Vec3f> P;
  std::string err;
  if (!TessellateHeightfield(nu, nv, Pz, &P, &mesh->uv, &mesh->indices, &err)) {
    tp.Error(err);
    return {};
  }
  mesh->p.reserve(P.size());
  for (auto &p : P) mesh->p.push_back(o2w.ApplyPoint(p));
  mesh->reverseOrientation = reverseOrientation;
  mesh->transformSwapsHandedness = o2w.SwapsHandedness();
  ShapeBuildResult r;
  r.mesh = std::move(mesh);
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "heightfield", CreateHeightfield);

}  // namespace
}  // namespace lsc
