// The geometry of a "trianglemesh" statement (P, indices, N, S, uv/st,
// faceIndices), checked as pbrt-v3 checks it; shared by the trianglemesh
// shape and --toply (which writes it to a PLY file).
#pragma once
#include <vector>

#include "geometry/ply.h"
#include "texture/texture.h"

namespace lsc {

// Object-space mesh data from tp's parameters. Problems are reported
// through tp (with the statement's location); returns false when there is
// no usable mesh (no "P", no "indices" for more than one triangle, an index
// out of range). Optional data that does not fit (too few uvs, wrong count
// of N, S or faceIndices) is dropped with an error, as pbrt-v3 does.
bool ReadTriangleMeshParams(const TextureParams &tp, TriangleMeshData *mesh, std::vector<int> *faceIndices);

}  // namespace lsc
