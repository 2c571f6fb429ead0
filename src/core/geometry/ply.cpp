#include "geometry/ply.h"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <memory>
#include <string_view>
#include <sys/stat.h>

#include "util/atomic_file.h"
#include "util/input_files.h"

namespace lsc {
namespace {

// ---------------------------------------------------------------- types

enum class Type : uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

int TypeSize(Type t) {
  switch (t) {
    case Type::Int8: case Type::UInt8: return 1;
    case Type::Int16: case Type::UInt16: return 2;
    case Type::Int32: case Type::UInt32: case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 1;
}

bool IsIntegral(Type t) { return t != Type::Float32 && t != Type::Float64; }

bool ParseType(std::string_view s, Type *t) {
  static const struct { const char *name; Type type; } kNames[] = {
      {"char", Type::Int8},     {"int8", Type::Int8},       {"uchar", Type::UInt8},     {"uint8", Type::UInt8},
      {"short", Type::Int16},   {"int16", Type::Int16},     {"ushort", Type::UInt16},   {"uint16", Type::UInt16},
      {"int", Type::Int32},     {"int32", Type::Int32},     {"uint", Type::UInt32},     {"uint32", Type::UInt32},
      {"float", Type::Float32}, {"float32", Type::Float32}, {"double", Type::Float64}, {"float64", Type::Float64}};
  for (const auto &n : kNames)
    if (s == n.name) {
      *t = n.type;
      return true;
    }
  return false;
}

struct Property {
  std::string name;
  bool list = false;
  Type type = Type::Float32;       // item type for lists
  Type countType = Type::UInt8;    // lists only
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> props;
};

enum class Format { Ascii, BinaryLE, BinaryBE };

// ---------------------------------------------------------------- input

class Source {
 public:
  virtual ~Source() = default;
  // Bytes read into dst (0 at end of input, < 0 on a read error).
  virtual long Read(char *dst, size_t n) = 0;
};

class GzSource : public Source {
 public:
  explicit GzSource(gzFile f) : f_(f) {}
  ~GzSource() override { gzclose(f_); }
  long Read(char *dst, size_t n) override { return gzread(f_, dst, unsigned(std::min<size_t>(n, 1u << 30))); }
  bool Direct() { return gzdirect(f_) != 0; }
  std::string Error() {
    int errnum = 0;
    const char *msg = gzerror(f_, &errnum);
    return errnum == Z_ERRNO ? std::strerror(errno) : (msg ? msg : "read error");
  }

 private:
  gzFile f_;
};

class MemSource : public Source {
 public:
  MemSource(const void *data, size_t size) : p_(static_cast<const char *>(data)), left_(size) {}
  long Read(char *dst, size_t n) override {
    n = std::min(n, left_);
    if (n) std::memcpy(dst, p_, n);
    p_ += n;
    left_ -= n;
    return long(n);
  }

 private:
  const char *p_;
  size_t left_;
};

// Buffered byte stream over a Source.
class Stream {
 public:
  Stream(Source *src, size_t bufferSize) : src_(src), buf_(std::max<size_t>(bufferSize, 64)) {}

  // Makes at least n bytes available at Ptr(); false at end of input.
  bool Ensure(size_t n) {
    if (end_ - pos_ >= n) return true;
    if (eof_ || failed_) return false;
    std::memmove(buf_.data(), buf_.data() + pos_, end_ - pos_);
    end_ -= pos_;
    consumed_ += pos_;
    pos_ = 0;
    if (buf_.size() < n) buf_.resize(n);
    while (end_ < n) {
      long r = src_->Read(buf_.data() + end_, buf_.size() - end_);
      if (r < 0) {
        failed_ = true;
        return false;
      }
      if (r == 0) {
        eof_ = true;
        return false;
      }
      end_ += size_t(r);
    }
    return true;
  }
  int Peek() { return (pos_ < end_ || Ensure(1)) ? static_cast<unsigned char>(buf_[pos_]) : -1; }
  int Get() {
    int c = Peek();
    if (c >= 0) ++pos_;
    return c;
  }
  const char *Ptr() const { return buf_.data() + pos_; }
  void Advance(size_t n) { pos_ += n; }
  uint64_t Offset() const { return consumed_ + pos_; }
  bool Failed() const { return failed_; }

 private:
  Source *src_;
  std::vector<char> buf_;
  size_t pos_ = 0, end_ = 0;
  uint64_t consumed_ = 0;
  bool eof_ = false, failed_ = false;
};

// ---------------------------------------------------------------- parser

constexpr size_t kMaxHeaderBytes = size_t(1) << 20;
constexpr size_t kMaxHeaderLine = 4096;
constexpr uint64_t kMaxListCount = uint64_t(1) << 24;

bool IsSpace(int c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> w;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsSpace(line[i])) ++i;
    size_t j = i;
    while (j < line.size() && !IsSpace(line[j])) ++j;
    if (j > i) w.push_back(line.substr(i, j - i));
    i = j;
  }
  return w;
}

bool ParseU64(std::string_view s, uint64_t *v) {
  auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

class Parser {
 public:
  Parser(std::string name, Stream *in, uint64_t sizeBound, bool boundIsExact, TriangleMeshData *out,
         std::vector<std::string> *warnings)
      : name_(std::move(name)), in_(in), bound_(sizeBound), exact_(boundIsExact), out_(out), warnings_(warnings) {}

  bool Run() { return ReadHeader() && CheckStructure() && CheckSizes() && ReadBody() && Finish(); }
  const std::string &Error() const { return error_; }

 private:
  bool Fail(const std::string &why) {
    if (error_.empty()) error_ = name_ + ": " + why;
    return false;
  }
  bool FailAt(const std::string &why) {  // with the ASCII line or binary offset
    if (format_ == Format::Ascii) return Fail("line " + std::to_string(line_) + ": " + why);
    return Fail(why + " (at byte " + std::to_string(in_->Offset()) + ")");
  }
  std::string Where() const {
    return "element \"" + elem_->name + "\" " + std::to_string(instance_ + 1) + " of " + std::to_string(elem_->count) +
           ", property \"" + prop_->name + "\"";
  }

  // ------------------------------------------------------------ header
  bool ReadLine(std::string *line) {
    line->clear();
    for (;;) {
      int c = in_->Get();
      if (c < 0) return false;
      if (++headerBytes_ > kMaxHeaderBytes) return Fail("header longer than 1 MiB (missing \"end_header\"?)");
      if (c == '\n') break;
      if (line->size() >= kMaxHeaderLine) return Fail("header line " + std::to_string(line_) + " is too long");
      line->push_back(char(c));
    }
    if (!line->empty() && line->back() == '\r') line->pop_back();
    ++line_;
    return true;
  }

  bool ReadHeader() {
    std::string line;
    line_ = 1;
    if (!ReadLine(&line) || line != "ply")
      return Fail("not a PLY file (expected \"ply\" on the first line)");
    bool haveFormat = false;
    for (;;) {
      int lineNo = line_;
      if (!ReadLine(&line)) {
        if (!error_.empty()) return false;
        return Fail("unexpected end of file in the header (expected \"end_header\")");
      }
      auto w = SplitWords(line);
      std::string where = "header line " + std::to_string(lineNo) + ": ";
      if (w.empty()) continue;
      if (w[0] == "comment" || w[0] == "obj_info") continue;
      if (w[0] == "end_header") break;
      if (w[0] == "format") {
        if (w.size() != 3) return Fail(where + "expected \"format <ascii|binary_little_endian|binary_big_endian> 1.0\"");
        if (w[1] == "ascii") format_ = Format::Ascii;
        else if (w[1] == "binary_little_endian") format_ = Format::BinaryLE;
        else if (w[1] == "binary_big_endian") format_ = Format::BinaryBE;
        else return Fail(where + "unknown format \"" + std::string(w[1]) + "\"");
        if (w[2] != "1.0" && w[2] != "1") return Fail(where + "unsupported PLY version \"" + std::string(w[2]) + "\"");
        haveFormat = true;
      } else if (w[0] == "element") {
        Element e;
        if (w.size() != 3 || !ParseU64(w[2], &e.count))
          return Fail(where + "expected \"element <name> <count>\"");
        e.name = std::string(w[1]);
        elements_.push_back(std::move(e));
      } else if (w[0] == "property") {
        if (elements_.empty()) return Fail(where + "\"property\" before any \"element\"");
        Property p;
        if (w.size() == 5 && w[1] == "list") {
          p.list = true;
          if (!ParseType(w[2], &p.countType) || !IsIntegral(p.countType))
            return Fail(where + "bad list count type \"" + std::string(w[2]) + "\" (expected an integer type)");
          if (!ParseType(w[3], &p.type)) return Fail(where + "unknown type \"" + std::string(w[3]) + "\"");
          p.name = std::string(w[4]);
        } else if (w.size() == 3 && w[1] != "list") {
          if (!ParseType(w[1], &p.type)) return Fail(where + "unknown type \"" + std::string(w[1]) + "\"");
          p.name = std::string(w[2]);
        } else {
          return Fail(where + "expected \"property <type> <name>\" or \"property list <count type> <type> <name>\"");
        }
        elements_.back().props.push_back(std::move(p));
      } else {
        return Fail(where + "unknown header keyword \"" + std::string(w[0]) + "\"");
      }
    }
    if (!haveFormat) return Fail("header has no \"format\" line");
    return true;
  }

  // Minimum bytes one instance of e occupies.
  uint64_t MinBytes(const Element &e) const {
    uint64_t b = 0;
    for (const Property &p : e.props)
      b += format_ == Format::Ascii ? 2 : uint64_t(TypeSize(p.list ? p.countType : p.type));
    return b;
  }

  bool CheckSizes() {
    const uint64_t remaining = bound_ > in_->Offset() ? bound_ - in_->Offset() : 0;
    // The last ASCII value may lack its trailing separator.
    uint64_t total = 0;
    for (const Element &e : elements_) {
      uint64_t mb = MinBytes(e);
      if (mb && e.count > (remaining + 1) / mb)
        return Fail("element \"" + e.name + "\" declares " + std::to_string(e.count) + " instances of at least " +
                    std::to_string(mb) + " bytes, but the file has only " + std::to_string(remaining) +
                    " bytes after the header" + (exact_ ? "" : " (uncompressed, at most)"));
      total += mb * e.count;
      if (total > remaining + 1)
        return Fail("the header declares at least " + std::to_string(total) + " bytes of data, but the file has only " +
                    std::to_string(remaining) + " after the header");
    }
    return true;
  }

  // Finds the vertex and face elements and the properties we use.
  bool CheckStructure() {
    for (size_t i = 0; i < elements_.size(); ++i) {
      const Element &e = elements_[i];
      if (e.name == "vertex" && vertexElem_ < 0) vertexElem_ = int(i);
      if (e.name == "face" && faceElem_ < 0) faceElem_ = int(i);
    }
    if (vertexElem_ < 0) return Fail("no \"vertex\" element");
    const Element &v = elements_[size_t(vertexElem_)];
    if (v.count > uint64_t(std::numeric_limits<int>::max()))
      return Fail("too many vertices (" + std::to_string(v.count) + ")");
    auto find = [&](const char *n) {
      for (size_t i = 0; i < v.props.size(); ++i)
        if (!v.props[i].list && v.props[i].name == n) return int(i);
      return -1;
    };
    slot_.assign(v.props.size(), -1);
    int x = find("x"), y = find("y"), z = find("z");
    if (x < 0 || y < 0 || z < 0) return Fail("vertex element lacks one of the properties x, y, z");
    slot_[size_t(x)] = 0; slot_[size_t(y)] = 1; slot_[size_t(z)] = 2;
    int nx = find("nx"), ny = find("ny"), nz = find("nz");
    if (nx >= 0 && ny >= 0 && nz >= 0) {
      hasN_ = true;
      slot_[size_t(nx)] = 3; slot_[size_t(ny)] = 4; slot_[size_t(nz)] = 5;
    }
    static const char *const kUV[4][2] = {{"u", "v"}, {"s", "t"}, {"texture_u", "texture_v"}, {"texture_s", "texture_t"}};
    for (const auto &pair : kUV) {
      int u = find(pair[0]), vv = find(pair[1]);
      if (u >= 0 && vv >= 0) {
        hasUV_ = true;
        slot_[size_t(u)] = 6; slot_[size_t(vv)] = 7;
        break;
      }
    }
    if (faceElem_ < 0 || elements_[size_t(faceElem_)].count == 0) return Fail("no faces (\"face\" element missing or empty)");
    const Element &f = elements_[size_t(faceElem_)];
    for (size_t i = 0; i < f.props.size(); ++i)
      if (f.props[i].list && (f.props[i].name == "vertex_indices" || f.props[i].name == "vertex_index")) {
        indexProp_ = int(i);
        break;
      }
    if (indexProp_ < 0) return Fail("face element has no list property \"vertex_indices\" (or \"vertex_index\")");
    return true;
  }

  // ------------------------------------------------------------ values
  bool ReadBinary(Type t, double *v) {
    int n = TypeSize(t);
    if (!in_->Ensure(size_t(n))) {
      if (in_->Failed()) return FailAt("read error (corrupt compressed data?) in " + Where());
      return FailAt("unexpected end of file in " + Where());
    }
    unsigned char b[8];
    std::memcpy(b, in_->Ptr(), size_t(n));
    in_->Advance(size_t(n));
    bool fileLittle = format_ == Format::BinaryLE;
    if (fileLittle != (std::endian::native == std::endian::little)) std::reverse(b, b + n);
    switch (t) {
      case Type::Int8: { int8_t x; std::memcpy(&x, b, 1); *v = x; break; }
      case Type::UInt8: { *v = b[0]; break; }
      case Type::Int16: { int16_t x; std::memcpy(&x, b, 2); *v = x; break; }
      case Type::UInt16: { uint16_t x; std::memcpy(&x, b, 2); *v = x; break; }
      case Type::Int32: { int32_t x; std::memcpy(&x, b, 4); *v = x; break; }
      case Type::UInt32: { uint32_t x; std::memcpy(&x, b, 4); *v = x; break; }
      case Type::Float32: { float x; std::memcpy(&x, b, 4); *v = x; break; }
      case Type::Float64: { double x; std::memcpy(&x, b, 8); *v = x; break; }
    }
    return true;
  }

  bool ReadAscii(double *v) {
    int c = in_->Peek();
    while (c >= 0 && IsSpace(c)) {
      if (c == '\n') ++line_;
      in_->Advance(1);
      c = in_->Peek();
    }
    if (c < 0) {
      if (in_->Failed()) return FailAt("read error (corrupt compressed data?) in " + Where());
      return FailAt("unexpected end of file: expected a value for " + Where());
    }
    char tok[128];
    size_t n = 0;
    while (c >= 0 && !IsSpace(c)) {
      if (n == sizeof(tok)) return FailAt("value too long for " + Where());
      tok[n++] = char(c);
      in_->Advance(1);
      c = in_->Peek();
    }
    const char *b = tok, *e = tok + n;
    if (b < e && *b == '+') ++b;
    auto r = std::from_chars(b, e, *v);
    if (r.ec != std::errc() || r.ptr != e) {
      if (r.ec == std::errc::result_out_of_range && r.ptr == e) {
        // Overflow / underflow: take strtod's answer (+-HUGE_VAL, 0 or a
        // denormal), as C readers of PLY do.
        std::string t(b, e);
        *v = std::strtod(t.c_str(), nullptr);
        return true;
      }
      return FailAt("expected a number for " + Where() + ", got \"" + std::string(tok, n) + "\"");
    }
    return true;
  }

  bool ReadValue(Type t, double *v) { return format_ == Format::Ascii ? ReadAscii(v) : ReadBinary(t, v); }

  bool ReadCount(const Property &p, uint64_t *count) {
    double c;
    if (!ReadValue(p.countType, &c)) return false;
    if (!(c >= 0) || c != std::floor(c)) return FailAt("invalid list length " + std::to_string(c) + " in " + Where());
    if (c > double(kMaxListCount)) return FailAt("list of " + std::to_string(uint64_t(c)) + " items in " + Where() + " is absurdly long");
    *count = uint64_t(c);
    return true;
  }

  // ------------------------------------------------------------ body
  bool ReadBody() {
    const Element &ve = elements_[size_t(vertexElem_)];
    const uint64_t nv = ve.count;
    // Plain files: counts were checked against the real size, so reserve.
    // Compressed: the bound is loose; grow with the data actually read.
    size_t reserveV = size_t(exact_ ? nv : std::min<uint64_t>(nv, 1 << 16));
    out_->p.reserve(reserveV);
    if (hasN_) out_->n.reserve(reserveV);
    if (hasUV_) out_->uv.reserve(reserveV);
    const uint64_t nf = elements_[size_t(faceElem_)].count;
    out_->indices.reserve(size_t(exact_ ? std::min<uint64_t>(nf * 3, uint64_t(1) << 28) : std::min<uint64_t>(nf * 3, 1 << 16)));

    std::vector<int64_t> face;
    for (size_t ei = 0; ei < elements_.size(); ++ei) {
      const Element &e = elements_[ei];
      elem_ = &e;
      if (e.props.empty()) continue;  // zero bytes per instance
      const int role = int(ei) == vertexElem_ ? 1 : int(ei) == faceElem_ ? 2 : 0;
      for (instance_ = 0; instance_ < e.count; ++instance_) {
        double vals[8] = {0, 0, 0, 0, 0, 0, 0, 0};
        for (size_t pi = 0; pi < e.props.size(); ++pi) {
          const Property &p = e.props[pi];
          prop_ = &p;
          if (!p.list) {
            double v;
            if (!ReadValue(p.type, &v)) return false;
            if (role == 1 && slot_[pi] >= 0) vals[slot_[pi]] = v;
            continue;
          }
          uint64_t count = 0;
          if (!ReadCount(p, &count)) return false;
          const bool indices = role == 2 && int(pi) == indexProp_;
          if (indices) face.clear();
          for (uint64_t k = 0; k < count; ++k) {
            double v;
            if (!ReadValue(p.type, &v)) return false;
            if (!indices) continue;
            if (!(v >= 0) || v >= double(nv) || v != std::floor(v))
              return FailAt("face " + std::to_string(instance_) + " references vertex " + FormatIndex(v) +
                            ", but there are only " + std::to_string(nv) + " vertices");
            face.push_back(int64_t(v));
          }
          if (indices) AddFace(face);
        }
        if (role == 1) {
          out_->p.emplace_back(float(vals[0]), float(vals[1]), float(vals[2]));
          if (hasN_) out_->n.emplace_back(float(vals[3]), float(vals[4]), float(vals[5]));
          if (hasUV_) out_->uv.emplace_back(float(vals[6]), float(vals[7]));
        }
      }
    }
    return true;
  }

  static std::string FormatIndex(double v) {
    if (v == std::floor(v) && std::abs(v) < 1e18) return std::to_string(int64_t(v));
    return std::to_string(v);
  }

  void AddFace(const std::vector<int64_t> &f) {
    std::vector<int> &idx = out_->indices;
    const size_t k = f.size();
    if (k < 3) {
      ++degenerateFaces_;
      return;
    }
    if (k == 3) {
      idx.insert(idx.end(), {int(f[0]), int(f[1]), int(f[2])});
    } else if (k == 4) {  // pbrt-v3's quad split
      idx.insert(idx.end(), {int(f[0]), int(f[1]), int(f[2]), int(f[3]), int(f[0]), int(f[2])});
    } else {
      ++polygonFaces_;
      for (size_t i = 1; i + 1 < k; ++i) idx.insert(idx.end(), {int(f[0]), int(f[i]), int(f[i + 1])});
    }
  }

  bool Finish() {
    if (warnings_) {
      if (polygonFaces_)
        warnings_->push_back(name_ + ": " + std::to_string(polygonFaces_) +
                             " faces with more than 4 vertices were triangulated as fans");
      if (degenerateFaces_)
        warnings_->push_back(name_ + ": ignored " + std::to_string(degenerateFaces_) + " faces with fewer than 3 vertices");
    }
    if (out_->indices.empty()) return Fail("no usable faces (all have fewer than 3 vertices)");
    return true;
  }

  std::string name_;
  Stream *in_;
  uint64_t bound_;
  bool exact_;
  TriangleMeshData *out_;
  std::vector<std::string> *warnings_;
  std::string error_;

  Format format_ = Format::Ascii;
  std::vector<Element> elements_;
  size_t headerBytes_ = 0;
  int line_ = 0;
  int vertexElem_ = -1, faceElem_ = -1, indexProp_ = -1;
  std::vector<int> slot_;  // vertex property -> 0..7 (x y z nx ny nz u v) or -1
  bool hasN_ = false, hasUV_ = false;
  uint64_t polygonFaces_ = 0, degenerateFaces_ = 0;
  // Current position, for messages.
  const Element *elem_ = nullptr;
  const Property *prop_ = nullptr;
  uint64_t instance_ = 0;
};

bool RunParser(const std::string &name, Source *src, uint64_t bound, bool exact, TriangleMeshData *out,
               std::string *error, std::vector<std::string> *warnings) {
  TriangleMeshData mesh;
  Stream in(src, size_t(std::min<uint64_t>(bound + 1, uint64_t(1) << 20)));
  Parser parser(name, &in, bound, exact, &mesh, warnings);
  if (!parser.Run()) {
    if (error) *error = parser.Error();
    return false;
  }
  *out = std::move(mesh);
  return true;
}

}  // namespace

bool ParsePly(const std::string &name, const void *data, size_t size, TriangleMeshData *out, std::string *error,
              std::vector<std::string> *warnings) {
  MemSource src(data, size);
  return RunParser(name, &src, size, true, out, error, warnings);
}

bool LoadPly(const std::string &path, TriangleMeshData *out, std::string *error, std::vector<std::string> *warnings) {
  std::string why;
  if (!CheckInputFile(path, &why)) {
    if (error) *error = path + ": " + why;
    return false;
  }
  struct stat st;
  if (stat(path.c_str(), &st) != 0) {
    if (error) *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  // Detect compression by content (gzread also reads plain files).
  bool compressed = false;
  if (FILE *f = std::fopen(path.c_str(), "rb")) {
    unsigned char magic[2] = {0, 0};
    compressed = std::fread(magic, 1, 2, f) == 2 && magic[0] == 0x1f && magic[1] == 0x8b;
    std::fclose(f);
  }
  gzFile gz = gzopen(path.c_str(), "rb");
  if (!gz) {
    if (error) *error = path + ": cannot open: " + std::strerror(errno);
    return false;
  }
  gzbuffer(gz, 1 << 18);
  GzSource src(gz);
  // zlib's deflate cannot expand data by more than about 1032:1.
  uint64_t size = uint64_t(st.st_size);
  uint64_t bound = compressed ? size * 1032 + 4096 : size;
  bool ok = RunParser(path, &src, bound, !compressed, out, error, warnings);
  return ok;
}

// ---------------------------------------------------------------- output

namespace {

class Sink {
 public:
  virtual ~Sink() = default;
  virtual bool Write(const char *data, size_t n) = 0;
  virtual bool Close() = 0;
};

class FileSink : public Sink {
 public:
  explicit FileSink(FILE *f) : f_(f) {}
  ~FileSink() override { if (f_) std::fclose(f_); }
  bool Write(const char *d, size_t n) override { return std::fwrite(d, 1, n, f_) == n; }
  bool Close() override {
    bool ok = std::fclose(f_) == 0;
    f_ = nullptr;
    return ok;
  }

 private:
  FILE *f_;
};

class GzSink : public Sink {
 public:
  explicit GzSink(gzFile f) : f_(f) {}
  ~GzSink() override { if (f_) gzclose(f_); }
  bool Write(const char *d, size_t n) override {
    while (n) {
      unsigned chunk = unsigned(std::min<size_t>(n, 1u << 30));
      if (gzwrite(f_, d, chunk) != int(chunk)) return false;
      d += chunk;
      n -= chunk;
    }
    return true;
  }
  bool Close() override {
    bool ok = gzclose(f_) == Z_OK;
    f_ = nullptr;
    return ok;
  }

 private:
  gzFile f_;
};

void AppendLE(std::string *s, const void *v, size_t n) {
  const char *b = static_cast<const char *>(v);
  if constexpr (std::endian::native == std::endian::little) {
    s->append(b, n);
  } else {
    for (size_t i = 0; i < n; ++i) s->push_back(b[n - 1 - i]);
  }
}

void AppendFloat(std::string *s, float v, bool binary) {
  if (binary) {
    AppendLE(s, &v, 4);
  } else {
    char buf[32];
    auto r = std::to_chars(buf, buf + sizeof(buf), v);  // shortest exact round trip
    s->append(buf, r.ptr);
  }
}

}  // namespace

bool WritePly(const std::string &path, const TriangleMeshData &mesh, bool binary, bool gzip, std::string *error,
              unsigned atomicFlags) {
  auto fail = [&](const std::string &why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  const size_t nv = mesh.p.size();
  if (mesh.indices.size() % 3 != 0) return fail("index count " + std::to_string(mesh.indices.size()) + " is not a multiple of 3");
  if (!mesh.n.empty() && mesh.n.size() != nv) return fail("normal count differs from vertex count");
  if (!mesh.uv.empty() && mesh.uv.size() != nv) return fail("uv count differs from vertex count");
  if (nv > size_t(std::numeric_limits<int>::max())) return fail("too many vertices");
  for (size_t i = 0; i < mesh.indices.size(); ++i)
    if (mesh.indices[i] < 0 || size_t(mesh.indices[i]) >= nv)
      return fail("index " + std::to_string(mesh.indices[i]) + " out of range (" + std::to_string(nv) + " vertices)");

  AtomicFile af(path, atomicFlags);
  std::unique_ptr<Sink> sink;
  if (gzip) {
    gzFile gz = gzopen(af.TempPath().c_str(), "wb6");
    if (!gz) return fail(std::string("cannot create: ") + std::strerror(errno));
    sink = std::make_unique<GzSink>(gz);
  } else {
    FILE *f = std::fopen(af.TempPath().c_str(), "wb");
    if (!f) return fail(std::string("cannot create: ") + std::strerror(errno));
    sink = std::make_unique<FileSink>(f);
  }

  std::string s;
  s += "ply\n";
  s += binary ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
  s += "comment written by lsc\n";
  s += "element vertex " + std::to_string(nv) + "\n";
  s += "property float x\nproperty float y\nproperty float z\n";
  if (!mesh.n.empty()) s += "property float nx\nproperty float ny\nproperty float nz\n";
  if (!mesh.uv.empty()) s += "property float u\nproperty float v\n";
  s += "element face " + std::to_string(mesh.indices.size() / 3) + "\n";
  s += "property list uchar int vertex_indices\n";
  s += "end_header\n";

  bool ok = true;
  auto flush = [&](bool force) {
    if (ok && (force || s.size() >= (size_t(1) << 20))) {
      ok = sink->Write(s.data(), s.size());
      s.clear();
    }
  };
  for (size_t i = 0; i < nv && ok; ++i) {
    float v[8];
    int k = 0;
    v[k++] = mesh.p[i].x; v[k++] = mesh.p[i].y; v[k++] = mesh.p[i].z;
    if (!mesh.n.empty()) { v[k++] = mesh.n[i].x; v[k++] = mesh.n[i].y; v[k++] = mesh.n[i].z; }
    if (!mesh.uv.empty()) { v[k++] = mesh.uv[i].x; v[k++] = mesh.uv[i].y; }
    for (int j = 0; j < k; ++j) {
      if (!binary && j) s.push_back(' ');
      AppendFloat(&s, v[j], binary);
    }
    if (!binary) s.push_back('\n');
    flush(false);
  }
  for (size_t t = 0; t < mesh.indices.size() && ok; t += 3) {
    if (binary) {
      s.push_back(char(3));
      for (int j = 0; j < 3; ++j) {
        int32_t x = mesh.indices[t + size_t(j)];
        AppendLE(&s, &x, 4);
      }
    } else {
      s += "3 " + std::to_string(mesh.indices[t]) + " " + std::to_string(mesh.indices[t + 1]) + " " +
           std::to_string(mesh.indices[t + 2]) + "\n";
    }
    flush(false);
  }
  flush(true);
  if (!sink->Close()) ok = false;
  if (!ok) return fail(std::string("write error: ") + std::strerror(errno));
  return af.Commit(error);
}

}  // namespace lsc
