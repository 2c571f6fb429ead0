#include "app/toply.h"

#include <cstdio>
#include <filesystem>
#include <set>

#include <sys/stat.h>

#include "geometry/triangle_mesh_params.h"
#include "parser/parser.h"
#include "scene/build_context.h"
#include "util/atomic_file.h"

namespace lsc {

int RunToPly(const SceneDescription &desc, bool quiet, bool permissive, const std::string &plyDirectory) {
  BuildOptions bo;
  bo.quiet = quiet;
  SceneBuildContext ctx(desc, bo);
  int count = 1, failures = 0;
  // The trianglemesh geometry goes into the PLY file; every other parameter
  // (alpha textures, material overrides on the shape) stays on the
  // statement. pbrt-v3 keeps only the alpha textures, which changes the
  // image of a shape that overrides material parameters.
  static const std::set<std::string> kGeometry = {"P", "indices", "N", "S", "uv", "st", "discarddegenerateUVs",
                                                  "faceIndices"};
  auto rewrite = [&](const Directive &d, Directive *out) {
    if (d.kind != DirectiveKind::Shape || d.strings.empty() || d.strings[0] != "trianglemesh") return false;
    TextureParams tp(d.params, ctx, d.span);
    TriangleMeshData mesh;
    if (!ReadTriangleMeshParams(tp, &mesh, nullptr)) return false;  // printed unchanged; the error was reported
    if (mesh.uv.size() > mesh.p.size()) mesh.uv.resize(mesh.p.size());
    if (!mesh.s.empty()) tp.Warning("PLY files do not store the tangents \"S\"; they are dropped");
    if (d.params.Has("faceIndices")) tp.Warning("PLY files do not store \"faceIndices\"; they are dropped");
    // pbrt-v3's names, mesh_00001.ply, ..., but never over an existing file
    // (the scene may read it): a taken name is skipped, with a note.
    char name[32];
    std::string path, err;
    bool written = false;
    for (int attempt = 0; attempt < 100000 && !written; ++attempt) {
      std::snprintf(name, sizeof name, "mesh_%05d.ply", count++);
      path = plyDirectory.empty() ? std::string(name) : (std::filesystem::path(plyDirectory) / name).string();
      struct stat st;
      if (::lstat(path.c_str(), &st) == 0) {
        if (!quiet) std::fprintf(stderr, "note: %s exists; not replacing it\n", path.c_str());
        continue;
      }
      written = WritePly(path, mesh, true, false, &err, AtomicFile::kNoReplace);
      if (!written && ::lstat(path.c_str(), &st) != 0) break;  // a real failure, not a name taken meanwhile
    }
    if (!written) {
      ctx.Error(d.span, "unable to write PLY file: " + err + "; the trianglemesh is printed as it was");
      ++failures;
      return false;
    }
    *out = d;
    out->strings[0] = "plymesh";
    ParamSet params;
    Param file;
    file.type = ParamType::String;
    file.typeName = "string";
    file.name = "filename";
    file.strings = {name};
    params.Add(file);
    for (const Param &p : d.params.Items())
      if (!kGeometry.count(p.name)) params.Add(p);
    out->params = std::move(params);
    return true;
  };
  std::string text = FormatScene(desc, rewrite);
  std::fputs(text.c_str(), stdout);
  ctx.FlushRepeats();
  int errors = 0;
  for (const Diagnostic &dg : ctx.diagnostics) errors += dg.severity == Diagnostic::Severity::Error;
  return failures || (errors > 0 && !permissive) ? 1 : 0;
}

}  // namespace lsc
