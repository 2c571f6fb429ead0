// PLY triangle meshes (pbrt-v3's "plymesh" shape, the scene generators and
// --toply).
//
// Reading: ASCII and binary (little/big endian), plain or gzip-compressed
// (.ply.gz; detected by content, not by name). Vertex properties x y z,
// nx ny nz, and texture coordinates named u v, s t, texture_u texture_v or
// texture_s texture_t (first complete pair in that order, as pbrt-v3), any
// scalar type (char..double, int8..float64). Faces: the list property
// "vertex_indices" (or "vertex_index"), any count/index types. Triangles are
// kept; quads (0,1,2,3) become (0,1,2) and (3,0,2), pbrt-v3's split (same
// diagonal and winding as (0,1,2),(0,2,3)); larger polygons become a fan
// (0,i,i+1) with a warning; faces with fewer than 3 vertices are skipped
// with a warning. Other elements and properties are skipped.
//
// Robustness: every count in the header is checked against what the file
// can hold before anything is allocated, memory grows only with data
// actually read, and any problem gives "<file>: <what was expected>" (with
// the line for ASCII bodies), never a crash.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "math/vecmath.h"

namespace lsc {

struct TriangleMeshData {
  std::vector<Vec3f> p, n;   // positions; normals (empty or one per vertex)
  std::vector<Vec2f> uv;     // empty or one per vertex
  std::vector<Vec3f> s;      // tangents (empty or one per vertex); not stored in PLY
  std::vector<int> indices;  // triangles: 3 per face
};

bool LoadPly(const std::string &path, TriangleMeshData *out, std::string *error,
             std::vector<std::string> *warnings = nullptr);

// Parses an uncompressed PLY held in memory; `name` is used in messages.
// (LoadPly's parser; also the fuzzing entry point.)
bool ParsePly(const std::string &name, const void *data, size_t size, TriangleMeshData *out,
              std::string *error, std::vector<std::string> *warnings = nullptr);

// Writes x y z [nx ny nz] [u v] as float and faces as "list uchar int
// vertex_indices"; binary = little endian; gzip = zlib-compressed stream
// (name it .ply.gz). Atomic (util/atomic_file.h). Tangents are not written.
// atomicFlags: util/atomic_file.h's AtomicFile::Flags (kNoReplace: fail if
// the file exists).
bool WritePly(const std::string &path, const TriangleMeshData &mesh, bool binary, bool gzip, std::string *error,
              unsigned atomicFlags = 0);

}  // namespace lsc
