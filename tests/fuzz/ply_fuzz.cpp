// libFuzzer entry for the PLY reader: any input must either parse into a
// consistent mesh or give an error; never crash, hang or allocate memory out
// of proportion to the input.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "geometry/ply.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
  lsc::TriangleMeshData mesh;
  std::string error;
  std::vector<std::string> warnings;
  if (!lsc::ParsePly("fuzz.ply", data, size, &mesh, &error, &warnings)) {
    if (error.rfind("fuzz.ply: ", 0) != 0) {
      std::fprintf(stderr, "error message does not name the file: %s\n", error.c_str());
      std::abort();
    }
    return 0;
  }
  const size_t nv = mesh.p.size();
  bool ok = mesh.indices.size() % 3 == 0 && !mesh.indices.empty() && (mesh.n.empty() || mesh.n.size() == nv) &&
            (mesh.uv.empty() || mesh.uv.size() == nv);
  for (int i : mesh.indices) ok = ok && i >= 0 && size_t(i) < nv;
  if (!ok) {
    std::fprintf(stderr, "inconsistent mesh: %zu vertices, %zu indices\n", nv, mesh.indices.size());
    std::abort();
  }
  return 0;
}
