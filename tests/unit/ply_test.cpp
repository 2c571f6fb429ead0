// PLY loading and writing: formats (ASCII, binary LE/BE, gzip), property
// types and names, quad split, polygons, skipped elements, malformed files.
#include <doctest/doctest.h>

#include <zlib.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>

#include "geometry/ply.h"

namespace fs = std::filesystem;
using namespace lsc;

namespace {

struct TempDir {
  fs::path path;
  TempDir() {
    char tmpl[] = "/tmp/lsc_ply_test_XXXXXX";
    path = mkdtemp(tmpl);
  }
  ~TempDir() { fs::remove_all(path); }
  std::string operator/(const std::string &name) const { return (path / name).string(); }
};

void WriteBytes(const std::string &path, const std::string &bytes) {
  std::ofstream f(path, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

std::string ReadBytes(const std::string &path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), {});
}

void WriteGz(const std::string &path, const std::string &bytes) {
  gzFile f = gzopen(path.c_str(), "wb");
  REQUIRE(f);
  REQUIRE(gzwrite(f, bytes.data(), unsigned(bytes.size())) == int(bytes.size()));
  gzclose(f);
}

// Appends a value of type T in the given byte order.
template <typename T> void Put(std::string *s, T v, bool big) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big != (std::endian::native == std::endian::big)) std::reverse(b, b + sizeof(T));
  s->append(b, sizeof(T));
}

// The same small mesh in any encoding: 5 vertices (x y z nx ny nz u v),
// one quad (0 1 2 3) and one triangle (1 4 2), plus an unrelated element
// with a list before and after the faces.
struct QuadMesh {
  std::vector<Vec3f> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {2, 0.5f, -1.25f}};
  std::vector<Vec3f> n = {{0, 0, 1}, {0, 0, 1}, {0, 0, -1}, {0.6f, 0.8f, 0}, {0, 1, 0}};
  std::vector<Vec2f> uv = {{0, 0}, {1, 0}, {1, 1}, {0, 1}, {0.25f, 0.75f}};
  std::vector<int> expectIndices = {0, 1, 2, 3, 0, 2, 1, 4, 2};  // pbrt-v3 quad split
};

std::string QuadHeader(const char *format) {
  return std::string("ply\nformat ") + format +
         " 1.0\ncomment test\nelement extra 2\nproperty short a\nproperty list uchar double blob\n"
         "element vertex 5\nproperty float x\nproperty double y\nproperty float32 z\nproperty uchar pad\n"
         "property float nx\nproperty float ny\nproperty float nz\nproperty float u\nproperty float v\n"
         "element face 2\nproperty int8 tag\nproperty list uint16 uint32 vertex_indices\n"
         "element tail 1\nproperty list int int stuff\nend_header\n";
}

std::string QuadBinary(bool big) {
  QuadMesh m;
  std::string s = QuadHeader(big ? "binary_big_endian" : "binary_little_endian");
  Put<int16_t>(&s, -7, big); Put<uint8_t>(&s, 2, big); Put<double>(&s, 1.5, big); Put<double>(&s, 2.5, big);
  Put<int16_t>(&s, 9, big); Put<uint8_t>(&s, 0, big);
  for (size_t i = 0; i < 5; ++i) {
    Put<float>(&s, m.p[i].x, big); Put<double>(&s, double(m.p[i].y), big); Put<float>(&s, m.p[i].z, big);
    Put<uint8_t>(&s, 0xab, big);
    Put<float>(&s, m.n[i].x, big); Put<float>(&s, m.n[i].y, big); Put<float>(&s, m.n[i].z, big);
    Put<float>(&s, m.uv[i].x, big); Put<float>(&s, m.uv[i].y, big);
  }
  Put<int8_t>(&s, -1, big); Put<uint16_t>(&s, 4, big);
  for (uint32_t i : {0u, 1u, 2u, 3u}) Put<uint32_t>(&s, i, big);
  Put<int8_t>(&s, 5, big); Put<uint16_t>(&s, 3, big);
  for (uint32_t i : {1u, 4u, 2u}) Put<uint32_t>(&s, i, big);
  Put<int32_t>(&s, 2, big); Put<int32_t>(&s, 77, big); Put<int32_t>(&s, 78, big);
  return s;
}

std::string QuadAscii() {
  std::string s = QuadHeader("ascii");
  s += "-7 2 1.5 2.5\r\n9 0\n";  // CRLF tolerated
  s += "0 0 0 171 0 0 1 0 0\n1 0 0 171 0 0 1 1 0\n1 1 0 171 0 0 -1 1 1\n0 1 0 171 0.6 0.8 0 0 1\n"
       "2 0.5 -1.25 171 0 1 0 0.25 0.75\n";
  s += "-1 4 0 1 2 3\n5 3 1 4 2\n2 77 78\n";
  return s;
}

void CheckQuadMesh(const TriangleMeshData &d) {
  QuadMesh m;
  REQUIRE(d.p.size() == 5);
  for (size_t i = 0; i < 5; ++i) {
    CHECK(d.p[i] == m.p[i]);
    CHECK(d.n[i] == m.n[i]);
    CHECK(d.uv[i].x == m.uv[i].x);
    CHECK(d.uv[i].y == m.uv[i].y);
  }
  CHECK(d.indices == m.expectIndices);
}

TriangleMeshData RandomMesh(int nv, int nt, bool normals, bool uvs, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-100.f, 100.f);
  TriangleMeshData m;
  for (int i = 0; i < nv; ++i) {
    m.p.emplace_back(u(rng), u(rng), u(rng) * 1e-6f);
    if (normals) m.n.emplace_back(u(rng), u(rng), u(rng));
    if (uvs) m.uv.emplace_back(u(rng), u(rng));
  }
  for (int i = 0; i < nt * 3; ++i) m.indices.push_back(int(rng() % unsigned(nv)));
  return m;
}

bool SameMesh(const TriangleMeshData &a, const TriangleMeshData &b) {
  if (a.p != b.p || a.n != b.n || a.indices != b.indices || a.uv.size() != b.uv.size()) return false;
  for (size_t i = 0; i < a.uv.size(); ++i)
    if (a.uv[i].x != b.uv[i].x || a.uv[i].y != b.uv[i].y) return false;
  return true;
}

}  // namespace

TEST_CASE("PLY: the same mesh in ASCII, binary LE/BE, and gzipped") {
  TempDir dir;
  std::string err;
  struct Case { const char *name; std::string bytes; };
  Case cases[] = {{"a.ply", QuadAscii()}, {"le.ply", QuadBinary(false)}, {"be.ply", QuadBinary(true)}};
  for (const Case &c : cases) {
    INFO(c.name);
    TriangleMeshData d;
    WriteBytes(dir / c.name, c.bytes);
    REQUIRE_MESSAGE(LoadPly(dir / c.name, &d, &err), err);
    CheckQuadMesh(d);
    std::string gz = dir / (std::string(c.name) + ".gz");
    WriteGz(gz, c.bytes);
    TriangleMeshData dz;
    REQUIRE_MESSAGE(LoadPly(gz, &dz, &err), err);
    CheckQuadMesh(dz);
    TriangleMeshData dm;
    REQUIRE_MESSAGE(ParsePly(c.name, c.bytes.data(), c.bytes.size(), &dm, &err), err);
    CheckQuadMesh(dm);
  }
}

TEST_CASE("PLY: WritePly round trips exactly (ascii, binary, gzip)") {
  TempDir dir;
  std::string err;
  for (bool binary : {false, true})
    for (bool gzip : {false, true})
      for (int variant = 0; variant < 3; ++variant) {
        TriangleMeshData m = RandomMesh(50, 80, variant != 1, variant != 2, unsigned(variant + 10 * binary + 20 * gzip));
        std::string path = dir / (std::string("w") + (binary ? "b" : "a") + std::to_string(variant) + (gzip ? ".ply.gz" : ".ply"));
        REQUIRE_MESSAGE(WritePly(path, m, binary, gzip, &err), err);
        std::string bytes = ReadBytes(path);
        CHECK((uint8_t(bytes[0]) == 0x1f) == gzip);
        TriangleMeshData back;
        REQUIRE_MESSAGE(LoadPly(path, &back, &err), err);
        CHECK_MESSAGE(SameMesh(m, back), path);
        for (auto &e : fs::directory_iterator(dir.path))
          CHECK(e.path().filename().string().find(".tmp.") == std::string::npos);
      }
  TriangleMeshData bad = RandomMesh(3, 1, false, false, 1);
  bad.indices.push_back(0);
  CHECK_FALSE(WritePly(dir / "bad.ply", bad, true, false, &err));
  bad.indices = {0, 1, 3};
  CHECK_FALSE(WritePly(dir / "bad.ply", bad, true, false, &err));
  CHECK_FALSE(fs::exists(dir / "bad.ply"));
  CHECK_FALSE(WritePly(dir / "no/dir/x.ply", RandomMesh(3, 1, false, false, 1), false, false, &err));
}

TEST_CASE("PLY: uv names, polygons, degenerate faces, vertex_index") {
  std::string err;
  std::vector<std::string> warnings;
  auto parse = [&](const std::string &s, TriangleMeshData *d) {
    warnings.clear();
    return ParsePly("t.ply", s.data(), s.size(), d, &err, &warnings);
  };
  const std::string verts6 = "0 0 0 1 2 3 4\n1 0 0 5 6 7 8\n1 1 0 0 0 0 0\n0 1 0 0 0 0 0\n-1 1 0 0 0 0 0\n-1 0 0 0 0 0 0\n";
  auto header = [](const char *a, const char *b, const char *c, const char *d, int faces, const char *list) {
    return std::string("ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n") +
           "property float " + a + "\nproperty float " + b + "\nproperty float " + c + "\nproperty float " + d +
           "\nelement face " + std::to_string(faces) + "\nproperty list " + list + "\nend_header\n";
  };
  TriangleMeshData d;
  // s/t used when there is no u/v; u/v preferred over s/t.
  REQUIRE_MESSAGE(parse(header("s", "t", "foo", "bar", 1, "uchar int vertex_indices") + verts6 + "3 0 1 2\n", &d), err);
  REQUIRE(d.uv.size() == 6);
  CHECK(d.uv[1].x == 5.f);
  CHECK(d.uv[1].y == 6.f);
  CHECK(d.n.empty());
  REQUIRE(parse(header("s", "t", "u", "v", 1, "uchar int vertex_indices") + verts6 + "3 0 1 2\n", &d));
  CHECK(d.uv[1].x == 7.f);
  CHECK(d.uv[1].y == 8.f);
  REQUIRE(parse(header("texture_s", "texture_t", "a", "b", 1, "uchar int vertex_indices") + verts6 + "3 0 1 2\n", &d));
  CHECK(d.uv[0].x == 1.f);
  REQUIRE(parse(header("texture_u", "q", "texture_v", "b", 1, "uchar int vertex_indices") + verts6 + "3 0 1 2\n", &d));
  CHECK(d.uv[0].y == 3.f);
  // Only nx, ny (no nz): no normals.
  REQUIRE(parse(header("nx", "ny", "a", "b", 1, "uchar int vertex_indices") + verts6 + "3 0 1 2\n", &d));
  CHECK(d.n.empty());

  // Hexagon -> fan with a warning; a 2-vertex face is skipped with a warning.
  REQUIRE_MESSAGE(parse(header("a", "b", "c", "d", 2, "int uint vertex_index") + verts6 + "6 0 1 2 3 4 5\n2 0 1\n", &d), err);
  CHECK(d.indices == std::vector<int>{0, 1, 2, 0, 2, 3, 0, 3, 4, 0, 4, 5});
  REQUIRE(warnings.size() == 2);
  CHECK(warnings[0].find("fan") != std::string::npos);
  CHECK(warnings[1].find("fewer than 3") != std::string::npos);
}

TEST_CASE("PLY: every scalar type name") {
  const char *types[] = {"char", "uchar", "short", "ushort", "int", "uint", "float", "double",
                         "int8", "uint8", "int16", "uint16", "int32", "uint32", "float32", "float64"};
  for (const char *t : types) {
    INFO(t);
    for (bool big : {false, true}) {
      std::string s = std::string("ply\nformat ") + (big ? "binary_big_endian" : "binary_little_endian") +
                      " 1.0\nelement vertex 3\nproperty " + t + " x\nproperty " + t + " y\nproperty " + t +
                      " z\nelement face 1\nproperty list " + (std::string(t).find("int") != std::string::npos || std::string(t).find("char") != std::string::npos || std::string(t).find("short") != std::string::npos ? t : "uchar") +
                      " " + t + " vertex_indices\nend_header\n";
      std::string name(t);
      auto put = [&](int v) {
        if (name == "char" || name == "int8") Put<int8_t>(&s, int8_t(v), big);
        else if (name == "uchar" || name == "uint8") Put<uint8_t>(&s, uint8_t(v), big);
        else if (name == "short" || name == "int16") Put<int16_t>(&s, int16_t(v), big);
        else if (name == "ushort" || name == "uint16") Put<uint16_t>(&s, uint16_t(v), big);
        else if (name == "int" || name == "int32") Put<int32_t>(&s, v, big);
        else if (name == "uint" || name == "uint32") Put<uint32_t>(&s, uint32_t(v), big);
        else if (name == "float" || name == "float32") Put<float>(&s, float(v), big);
        else Put<double>(&s, double(v), big);
      };
      for (int v : {0, 1, 2, 3, 4, 5, 6, 7, 8}) put(v);
      bool floatType = name.find("float") != std::string::npos || name == "double";
      if (floatType) Put<uint8_t>(&s, 3, big); else put(3);
      for (int v : {2, 0, 1}) put(v);
      TriangleMeshData d;
      std::string err;
      REQUIRE_MESSAGE(ParsePly("types.ply", s.data(), s.size(), &d, &err), err);
      REQUIRE(d.p.size() == 3);
      CHECK(d.p[1] == Vec3f(3, 4, 5));
      CHECK(d.indices == std::vector<int>{2, 0, 1});
    }
  }
}

TEST_CASE("PLY: malformed files give errors naming the file") {
  TempDir dir;
  std::string err;
  TriangleMeshData d;
  auto bad = [&](const std::string &bytes, const char *expect) {
    err.clear();
    bool ok = ParsePly("bad.ply", bytes.data(), bytes.size(), &d, &err);
    CHECK_MESSAGE(!ok, bytes.substr(0, 200));
    CHECK_MESSAGE(err.rfind("bad.ply: ", 0) == 0, err);
    CHECK_MESSAGE(err.find(expect) != std::string::npos, err);
  };
  const std::string hdr = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n";
  bad("", "not a PLY file");
  bad("plx\n", "not a PLY file");
  bad("ply\nformat ascii 1.0\nelement vertex 3\n", "end_header");
  bad("ply\nformat ascii 2.0\nend_header\n", "version");
  bad("ply\nformat weird 1.0\nend_header\n", "unknown format");
  bad("ply\nelement vertex 3\nproperty float x\nend_header\n", "format");
  bad("ply\nformat ascii 1.0\nproperty float x\nend_header\n", "before any");
  bad("ply\nformat ascii 1.0\nelement vertex 3\nproperty float128 x\nend_header\n", "unknown type");
  bad("ply\nformat ascii 1.0\nelement vertex 3\nproperty list float int x\nend_header\n", "list count type");
  bad("ply\nformat ascii 1.0\nelement vertex -3\nend_header\n", "element <name> <count>");
  bad("ply\nformat ascii 1.0\nbogus line\nend_header\n", "unknown header keyword");
  bad("ply\n" + std::string(5000, 'c') + "\n", "too long");
  bad("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nend_header\n0 0\n0 0\n0 0\n", "x, y, z");
  bad("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n", "no faces");
  bad("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int other\nend_header\n0 0 0\n3 0 0 0\n", "vertex_indices");
  // Body problems.
  bad(hdr + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", "references vertex 3");
  bad(hdr + "0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n", "references vertex -1");
  bad(hdr + "0 0 0\n1 0 0\n0 1 0\n3 0 1.5 2\n", "references vertex");
  bad(hdr + "0 0 0\n1 0 0\n0 1 0\n", "declares at least 20 bytes");
  bad(hdr + "0 0 0\n1 0 0\n0 1 0\n3 0 1", "unexpected end of file: expected a value for element \"face\" 1 of 1");
  bad(hdr + "0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n", "line 11: expected a number for element \"vertex\" 2 of 3, property \"y\"");
  bad(hdr + "0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n", "list length");
  // Huge declared counts: rejected before allocating anything.
  bad("ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n" + std::string(100, '\0'),
      "declares 1000000000");
  bad("ply\nformat ascii 1.0\nelement vertex 18446744073709551615\nproperty float x\nproperty float y\n"
      "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n",
      "too many vertices");
  // Huge list count in a binary face.
  {
    std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                    "property float z\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
    for (int i = 0; i < 9; ++i) Put<float>(&s, 0.f, false);
    Put<uint32_t>(&s, 4000000000u, false);
    bad(s + std::string(64, '\0'), "absurdly long");
    // A list that fits the cap but not the file: end of file, not a crash.
    std::string t = s.substr(0, s.size() - 4);
    Put<uint32_t>(&t, 1000000u, false);
    bad(t + std::string(64, '\0'), "end of file");
  }
  // Elements with no properties and absurd counts cost nothing.
  {
    std::string s = "ply\nformat ascii 1.0\nelement nothing 18446744073709551615\n" + hdr.substr(20) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    REQUIRE_MESSAGE(ParsePly("ok.ply", s.data(), s.size(), &d, &err), err);
    CHECK(d.indices.size() == 3);
  }
  // Truncations of a valid binary and ASCII file at every length never
  // crash and never succeed.
  for (const std::string &full : {QuadBinary(false), QuadAscii()}) {
    size_t headerEnd = full.find("end_header\n") + 11;
    for (size_t len = 0; len < full.size() - 1; ++len) {
      // ASCII: cutting the last newline or inside the trailing "78" (still
      // a number) legitimately parses; stop before the final list.
      if (full[0] == 'p' && full.find("ascii") != std::string::npos && len >= full.size() - 3) break;
      std::string t = full.substr(0, len);
      if (ParsePly("trunc.ply", t.data(), t.size(), &d, &err)) {
        FAIL_CHECK("truncated at " << len << " of " << full.size() << " (header ends at " << headerEnd << ") parsed");
      }
    }
  }
  // Files on disk: missing, directory, truncated and corrupted gzip.
  CHECK_FALSE(LoadPly(dir / "missing.ply", &d, &err));
  CHECK(err.find("missing.ply") != std::string::npos);
  CHECK_FALSE(LoadPly(dir.path.string(), &d, &err));
  std::string bin = QuadBinary(false);
  WriteGz(dir / "t.ply.gz", bin);
  std::string gz = ReadBytes(dir / "t.ply.gz");
  WriteBytes(dir / "cut.ply.gz", gz.substr(0, gz.size() / 2));
  CHECK_FALSE(LoadPly(dir / "cut.ply.gz", &d, &err));
  CHECK(err.find("cut.ply.gz") != std::string::npos);
  std::string corrupt = gz;
  for (size_t i = 20; i < corrupt.size() - 8; i += 7) corrupt[i] = char(corrupt[i] ^ 0x5a);
  WriteBytes(dir / "corrupt.ply.gz", corrupt);
  CHECK_FALSE(LoadPly(dir / "corrupt.ply.gz", &d, &err));
  // A tiny gzip claiming a billion vertices.
  WriteGz(dir / "huge.ply.gz", "ply\nformat binary_little_endian 1.0\nelement vertex 1000000000\nproperty float x\n"
                               "property float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n");
  CHECK_FALSE(LoadPly(dir / "huge.ply.gz", &d, &err));
  CHECK(err.find("declares") != std::string::npos);
}

TEST_CASE("PLY: the reference assets load (skipped without ../shared)") {
  std::string meshes = std::string(LSC_SHARED_DIR) + "/refs/scenes/meshes";
  if (!fs::exists(meshes)) {
    MESSAGE("skipped: " << meshes << " not found");
    return;
  }
  std::string err;
  TriangleMeshData box, torus;
  REQUIRE_MESSAGE(LoadPly(meshes + "/box_ascii.ply", &box, &err), err);
  CHECK(box.p.size() == 24);
  CHECK(box.uv.size() == 24);
  CHECK(box.indices.size() == 6 * 2 * 3);
  REQUIRE_MESSAGE(LoadPly(meshes + "/torus_binary.ply", &torus, &err), err);
  CHECK(torus.p.size() == 1225);
  CHECK(torus.n.size() == 1225);
  CHECK(torus.uv.size() == 1225);
  CHECK(torus.indices.size() == 2304 * 3);
  for (const Vec3f &n : torus.n) CHECK(Length(n) == doctest::Approx(1.f).epsilon(1e-3));
}
