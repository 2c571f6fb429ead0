// pbrt-v3's "plymesh" shape: a PLY file (geometry/ply.h) as a triangle mesh.
#include "geometry/ply.h"
#include "geometry/shape.h"
#include "scene/build_context.h"

namespace lsc {
namespace {

ShapeBuildResult CreatePlyMesh(const Transform &o2w, bool reverseOrientation, const TextureParams &tp) {
  std::string filename = tp.GetFilename("filename", "");
  if (filename.empty()) {
    tp.Error("plymesh: \"string filename\" not given");
    return {};
  }
  TriangleMeshData data;
  std::string err;
  std::vector<std::string> warnings;
  if (!LoadPly(filename, &data, &err, &warnings)) {
    tp.Error("Couldn't load PLY file: " + err);
    return {};
  }
  for (auto &w : warnings) tp.Warning(w);
  if (tp.params.Has("displacementedgelength") || tp.params.Has("displacement"))
    tp.Warning("plymesh displacement is not supported; ignoring it");
  tp.GetFloat("edgelength", 1.f);
  auto mesh = std::make_shared<TriangleMesh>();
  mesh->indices = std::move(data.indices);
  for (int i : mesh->indices)
    if (i < 0 || size_t(i) >= data.p.size()) {
      tp.Error("plymesh \"" + filename + "\": vertex index out of range");
      return {};
    }
  if (mesh->indices.empty()) return {};
  mesh->p.reserve(data.p.size());
  for (auto &p : data.p) mesh->p.push_back(o2w.ApplyPoint(p));
  if (data.n.size() == data.p.size())
    for (auto &n : data.n) mesh->n.push_back(o2w.ApplyNormal(n));
  if (data.s.size() == data.p.size())
    for (auto &s : data.s) mesh->s.push_back(o2w.ApplyVector(s));
  if (data.uv.size() == data.p.size()) mesh->uv = std::move(data.uv);
  mesh->reverseOrientation = reverseOrientation;
  mesh->transformSwapsHandedness = o2w.SwapsHandedness();
  mesh->alphaMask = tp.GetFloatTextureOrNull("alpha");
  if (auto *a = tp.params.Find("alpha", ParamType::Float); a && !a->numbers.empty() && a->numbers[0] != 0)
    mesh->alphaMask = nullptr;
  mesh->shadowAlphaMask = tp.GetFloatTextureOrNull("shadowalpha");
  if (auto *a = tp.params.Find("shadowalpha", ParamType::Float); a && !a->numbers.empty() && a->numbers[0] != 0)
    mesh->shadowAlphaMask = nullptr;
  ShapeBuildResult r;
  r.mesh = std::move(mesh);
  return r;
}

LSC_REGISTER_PLUGIN(ShapeRegistry, "plymesh", CreatePlyMesh);

}  // namespace
}  // namespace lsc
