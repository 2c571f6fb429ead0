#include "image/light_group_exr.h"

#include <ImfChannelList.h>
#include <ImfOutputFile.h>
#include <half.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "image/exr_file.h"
#include "util/atomic_file.h"

namespace lsc {
namespace {

constexpr const char *kFormatTag = "lightgroups-1";
constexpr size_t kChunkBytes = size_t(8) << 20;  // target size of one row chunk
constexpr size_t kPixelBlock = 64;                // pixels transposed at a time
const char *const kHalfPrefix[2] = {"halfA.", "halfB."};
const char *const kRGB[3] = {"R", "G", "B"};

int ChunkRows(size_t bytesPerRow, int height) {
  size_t rows = std::max<size_t>(1, kChunkBytes / std::max<size_t>(1, bytesPerRow));
  // Multiples of 32 rows match OpenEXR's largest scanline block (PIZ, B44).
  if (rows >= 32) rows -= rows % 32;
  return int(std::min<size_t>(rows, size_t(height)));
}

std::string JoinInts(const std::vector<int> &v) {
  std::string s;
  for (size_t i = 0; i < v.size(); ++i) s += (i ? " " : "") + std::to_string(v[i]);
  return s;
}

std::vector<int> SplitInts(const std::string &s) {
  std::vector<int> out;
  std::istringstream in(s);
  long v;
  while (in >> v) out.push_back(int(v));
  return out;
}

std::vector<int64_t> DefaultHalfSamples(int64_t spp) { return {(spp + 1) / 2, spp / 2}; }

// An EXR opened for reading, with what the readers need of its header.
struct ExrInput {
  std::unique_ptr<Imf::InputFile> file;
  Imath::Box2i dataWindow, displayWindow;
  int width = 0, height = 0;
  std::vector<std::string> channels;  // in the file's (alphabetical) order
  std::vector<Imf::PixelType> types;  // per channel
  const Imf::Header &Header() const { return file->header(); }
};

bool OpenExr(const std::string &path, ExrInput *in, std::string *why) {
  if (!OpenExrInput(path, &in->file, why)) return false;
  const Imf::Header &h = in->file->header();
  in->dataWindow = h.dataWindow();
  in->displayWindow = h.displayWindow();
  in->width = in->dataWindow.max.x - in->dataWindow.min.x + 1;
  in->height = in->dataWindow.max.y - in->dataWindow.min.y + 1;
  for (auto it = h.channels().begin(); it != h.channels().end(); ++it) {
    in->channels.emplace_back(it.name());
    in->types.push_back(it.channel().type);
  }
  return true;
}

// Reads rows [y0, y1) (relative to the data window) of all channels as
// interleaved float, from a scanline or tiled file.
bool ReadRows(ExrInput *in, int y0, int y1, std::vector<float> *buf, std::string *why) {
  const size_t C = in->channels.size();
  buf->resize(size_t(y1 - y0) * size_t(in->width) * C);
  const int ay0 = in->dataWindow.min.y + y0;
  try {
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < C; ++c)
      fb.insert(in->channels[c], InterleavedFloatSlice(buf->data(), in->dataWindow, ay0, int(C), int(c)));
    in->file->setFrameBuffer(fb);
    in->file->readPixels(ay0, ay0 + (y1 - y0) - 1);
    return true;
  } catch (const std::exception &e) {
    *why = std::string("cannot read pixels (truncated or corrupt file?): ") + e.what();
    return false;
  }
}

// An EXR being written row chunk by row chunk, in increasing y: Open()
// writes the header (channels in the order of `names`), Buffer() is one
// chunk of interleaved float rows to fill, Write(n) stores its first n rows.
// OpenEXR converts pixel types only when reading, so half channels are
// converted here into a second, half-sized buffer; UINT channels are stored
// as float. Finish() writes the offset table and checks the file.
class ExrRowWriter {
 public:
  bool Open(const std::string &path, Imf::Header header, const std::vector<std::string> &names,
            const std::vector<Imf::PixelType> &types, int rowsPerChunk, std::string *why) {
    InitExrThreads();
    try {
      path_ = path;
      names_ = names;
      C_ = int(names.size());
      halfIndex_.assign(size_t(C_), -1);
      numHalf_ = 0;
      for (int c = 0; c < C_; ++c) {
        const bool half = types[size_t(c)] == Imf::HALF;
        if (half) halfIndex_[size_t(c)] = numHalf_++;
        header.channels().insert(names[size_t(c)], Imf::Channel(half ? Imf::HALF : Imf::FLOAT));
      }
      SetExrCapDate(&header);
      dw_ = header.dataWindow();
      W_ = dw_.max.x - dw_.min.x + 1;
      H_ = dw_.max.y - dw_.min.y + 1;
      rowsPerChunk_ = std::max(1, rowsPerChunk);
      out_ = std::make_unique<Imf::OutputFile>(path.c_str(), header);
      buf_.assign(size_t(rowsPerChunk_) * size_t(W_) * size_t(C_), 0.f);
      halfBuf_.resize(size_t(rowsPerChunk_) * size_t(W_) * size_t(numHalf_));
      return true;
    } catch (const std::exception &e) {
      *why = e.what();
      return false;
    }
  }
  int RowsPerChunk() const { return rowsPerChunk_; }
  int NextRow() const { return nextRow_; }
  int Height() const { return H_; }
  float *Buffer() { return buf_.data(); }
  bool Write(int n, std::string *why) {
    try {
      if (!out_ || n < 0 || n > rowsPerChunk_ || nextRow_ + n > H_) {
        *why = "internal error: EXR rows written out of range";
        return false;
      }
      const size_t np = size_t(n) * size_t(W_);
      if (numHalf_ > 0)
        for (size_t p = 0; p < np; ++p)
          for (int c = 0; c < C_; ++c)
            if (int hc = halfIndex_[size_t(c)]; hc >= 0)
              halfBuf_[p * size_t(numHalf_) + size_t(hc)] = Imath::half(buf_[p * size_t(C_) + size_t(c)]);
      Imf::FrameBuffer fb;
      const size_t halfStride = sizeof(Imath::half) * size_t(numHalf_);
      const int y0 = nextRow_;
      for (int c = 0; c < C_; ++c) {
        if (int hc = halfIndex_[size_t(c)]; hc >= 0)
          fb.insert(names_[size_t(c)], Imf::Slice::Make(Imf::HALF, halfBuf_.data() + hc,
                                                        Imath::V2i(dw_.min.x, dw_.min.y + y0), W_, 1, halfStride,
                                                        halfStride * size_t(W_)));
        else
          fb.insert(names_[size_t(c)], InterleavedFloatSlice(buf_.data(), dw_, dw_.min.y + y0, C_, c));
      }
      out_->setFrameBuffer(fb);
      out_->writePixels(n);
      nextRow_ += n;
      return true;
    } catch (const std::exception &e) {
      *why = e.what();
      return false;
    }
  }
  bool Finish(std::string *why) {
    if (nextRow_ != H_) {
      *why = "only " + std::to_string(nextRow_) + " of " + std::to_string(H_) + " rows were written";
      return false;
    }
    try {
      out_.reset();  // the destructor writes the offset table (errors swallowed; checked below)
    } catch (const std::exception &e) {
      *why = e.what();
      return false;
    }
    return ExrFileIsComplete(path_, why);
  }

 private:
  std::string path_;
  std::unique_ptr<Imf::OutputFile> out_;
  std::vector<std::string> names_;
  std::vector<int> halfIndex_;
  int C_ = 0, numHalf_ = 0, W_ = 0, H_ = 0, rowsPerChunk_ = 1, nextRow_ = 0;
  Imath::Box2i dw_;
  std::vector<float> buf_;
  std::vector<Imath::half> halfBuf_;
};

// Writes a whole EXR: fill(y0, y1, rows, why) fills `rows` with rows [y0, y1)
// of the data window, interleaved float in the order of `names`.
template <typename Fill>
bool WriteExrRows(const std::string &path, Imf::Header header, const std::vector<std::string> &names,
                  const std::vector<Imf::PixelType> &types, int rowsPerChunk, Fill &&fill, std::string *why) {
  ExrRowWriter w;
  if (!w.Open(path, std::move(header), names, types, rowsPerChunk, why)) return false;
  for (int y0 = 0; y0 < w.Height(); y0 += w.RowsPerChunk()) {
    const int y1 = std::min(w.Height(), y0 + w.RowsPerChunk());
    if (!fill(y0, y1, w.Buffer(), why) || !w.Write(y1 - y0, why)) return false;
  }
  return w.Finish(why);
}

}  // namespace

// The light-group EXR of WriteLightGroupExr, streamed: the header (channels,
// metadata) from the image's shape, then rows converted from a
// LightGroupImage's accumulators chunk by chunk.
struct LightGroupExrStream::Impl {
  std::unique_ptr<AtomicFile> file;
  ExrRowWriter writer;
  int W = 0, H = 0, G = 0, NH = 1, C = 0;
  bool groups = false, halves = false;
  std::vector<double> wsum;
  std::string path;
};

LightGroupExrStream::LightGroupExrStream() = default;
LightGroupExrStream::~LightGroupExrStream() = default;

bool LightGroupExrStream::Open(const std::string &path, const LightGroupImage &shape, int height,
                               std::string *error, const ExrWriteOptions &options) {
  auto fail = [&](const std::string &why) {
    impl_.reset();
    if (error) *error = path + ": " + why;
    return false;
  };
  impl_ = std::make_unique<Impl>();
  Impl &m = *impl_;
  m.path = path;
  const int W = shape.Width(), H = height, G = shape.NumGroups();
  if (W <= 0 || H <= 0) return fail("cannot write an empty light-group image");
  if (shape.NumHalves() != 1 && shape.NumHalves() != 2)
    return fail("light-group image has " + std::to_string(shape.NumHalves()) + " halves (expected 1 or 2)");
  const bool groups = options.writeGroups && G > 0;
  const bool halves = groups && options.writeHalves && shape.NumHalves() == 2;

  // Channel list: beauty, groups, halves.
  std::vector<std::string> names = {"R", "G", "B"};
  if (groups)
    for (int g = 0; g < G; ++g) {
      if (shape.Groups()[size_t(g)].name.empty()) return fail("light group " + std::to_string(g) + " has no name");
      for (const char *c : kRGB) names.push_back(shape.Groups()[size_t(g)].name + "." + c);
    }
  if (halves)
    for (int h = 0; h < 2; ++h)
      for (int g = 0; g < G; ++g)
        for (const char *c : kRGB) names.push_back(kHalfPrefix[h] + shape.Groups()[size_t(g)].name + "." + c);
  {
    std::set<std::string> seen;
    for (const std::string &n : names)
      if (!seen.insert(n).second) return fail("duplicate EXR channel \"" + n + "\" (light-group names clash)");
  }
  const int C = int(names.size());

  std::vector<Imf::PixelType> types(size_t(C), Imf::FLOAT);
  for (int c = 0; c < C; ++c)
    if (c < 3 ? options.halfFloatBeauty : options.halfFloatGroups) types[size_t(c)] = Imf::HALF;
  const Imath::V2i origin(shape.originX, shape.originY);
  Imf::Header header(Imath::Box2i(Imath::V2i(0, 0), Imath::V2i((shape.fullWidth > 0 ? shape.fullWidth : W) - 1,
                                                              (shape.fullHeight > 0 ? shape.fullHeight : H) - 1)),
                     Imath::Box2i(origin, origin + Imath::V2i(W - 1, H - 1)));
  std::string why;
  if (!SetExrCompression(&header, options.compression, &why)) return fail(why);
  SetExrString(&header, "lsc:format", kFormatTag);
  SetExrInt(&header, "lsc:spp", int(std::clamp<int64_t>(shape.samplesPerPixel, 0, INT32_MAX)));
  SetExrString(&header, "lsc:seed", std::to_string(shape.seed));
  SetExrInt(&header, "lsc:halves", halves ? 2 : 1);
  if (!options.sceneHash.empty()) SetExrString(&header, "lsc:sceneHash", options.sceneHash);
  if (groups) {
    std::vector<std::string> gn, gl;
    for (const LightGroup &lg : shape.Groups()) {
      gn.push_back(lg.name);
      gl.push_back(JoinInts(lg.lights));
    }
    SetExrStrings(&header, "lsc:groups", gn);
    SetExrStrings(&header, "lsc:groupLights", gl);
  }
  if (halves) {
    std::vector<int64_t> hs = options.halfSamples.size() == 2 ? options.halfSamples
                                                               : DefaultHalfSamples(shape.samplesPerPixel);
    for (int64_t &v : hs) v = std::max<int64_t>(0, v);
    SetExrInts(&header, "lsc:halfSpp", hs);
  }

  m.W = W;
  m.H = H;
  m.G = G;
  m.NH = shape.NumHalves();
  m.C = C;
  m.groups = groups;
  m.halves = halves;
  const int rows = ChunkRows(size_t(W) * size_t(C) * sizeof(float), H);
  m.wsum.resize(size_t(rows) * size_t(W));
  m.file = std::make_unique<AtomicFile>(path);
  if (!m.writer.Open(m.file->TempPath(), header, names, types, rows, &why)) return fail(why);
  return true;
}

int LightGroupExrStream::NextRow() const { return impl_ ? impl_->writer.NextRow() : 0; }

bool LightGroupExrStream::Append(const LightGroupImage &image, int firstRow, int numRows, std::string *error) {
  if (!impl_) {
    if (error) *error = "light-group EXR stream is not open";
    return false;
  }
  Impl &m = *impl_;
  auto fail = [&](const std::string &why) {
    if (error) *error = m.path + ": " + why;
    impl_.reset();  // removes the temporary file
    return false;
  };
  if (image.Width() != m.W || image.NumGroups() != m.G || image.NumHalves() != m.NH || firstRow < 0 ||
      numRows < 0 || firstRow + numRows > image.Height() || m.writer.NextRow() + numRows > m.H)
    return fail("internal error: rows appended do not match the image being written");
  const int W = m.W, G = m.G, NH = m.NH, C = m.C;
  const bool groups = m.groups, halves = m.halves;
  std::string why;
  for (int r0 = 0; r0 < numRows; r0 += m.writer.RowsPerChunk()) {
    const int r1 = std::min(numRows, r0 + m.writer.RowsPerChunk());
    float *buf = m.writer.Buffer();
    const size_t p0 = size_t(firstRow + r0) * size_t(W), np = size_t(r1 - r0) * size_t(W);
    std::fill(buf, buf + ptrdiff_t(np * size_t(C)), 0.f);
    std::vector<double> &wsum = m.wsum;
    for (size_t i = 0; i < np; ++i) {
      double w = 0;
      for (int h = 0; h < NH; ++h) w += image.Weight(h)[p0 + i];
      wsum[i] = w;
    }
    // Same arithmetic as LightGroupImage::GroupRGB / Combine, so that the
    // file holds exactly the values the film reports. Pixels go in blocks so
    // that the interleaved rows being filled stay in cache while every
    // group's planar buffer is streamed.
    for (size_t b0 = 0; b0 < np; b0 += kPixelBlock) {
      const size_t b1 = std::min(np, b0 + kPixelBlock);
      for (int g = 0; g < G; ++g) {
        for (size_t i = b0; i < b1; ++i) {
          double r = 0, gg = 0, b = 0;
          for (int h = 0; h < NH; ++h) {
            const float *s = image.Sum(h, g) + (p0 + i) * 3;
            r += s[0]; gg += s[1]; b += s[2];
          }
          float v[3] = {0.f, 0.f, 0.f};
          if (wsum[i] != 0) {
            v[0] = float(r / wsum[i]);
            v[1] = float(gg / wsum[i]);
            v[2] = float(b / wsum[i]);
          }
          float *px = &buf[i * size_t(C)];
          for (int c = 0; c < 3; ++c) px[c] += v[c];  // beauty
          if (groups)
            for (int c = 0; c < 3; ++c) px[3 + 3 * g + c] = v[c];
        }
        if (halves)
          for (int h = 0; h < 2; ++h) {
            const int base = 3 + 3 * G + 3 * (h * G + g);
            const float *s = image.Sum(h, g) + p0 * 3;
            const float *wt = image.Weight(h) + p0;
            for (size_t i = b0; i < b1; ++i) {
              float *px = &buf[i * size_t(C) + size_t(base)];
              double w = wt[i];
              for (int c = 0; c < 3; ++c) px[c] = w != 0 ? float(double(s[i * 3 + size_t(c)]) / w) : 0.f;
            }
          }
      }
    }
    if (!m.writer.Write(r1 - r0, &why)) return fail(why);
  }
  return true;
}

bool LightGroupExrStream::Commit(std::string *error) {
  if (!impl_) {
    if (error) *error = "light-group EXR stream is not open";
    return false;
  }
  std::string why;
  if (!impl_->writer.Finish(&why)) {
    if (error) *error = impl_->path + ": " + why;
    impl_.reset();
    return false;
  }
  bool ok = impl_->file->Commit(error);
  impl_.reset();
  return ok;
}

bool WriteLightGroupExr(const std::string &path, const LightGroupImage &image, std::string *error,
                        const ExrWriteOptions &options) {
  LightGroupExrStream stream;
  return stream.Open(path, image, image.Height(), error, options) &&
         stream.Append(image, 0, image.Height(), error) && stream.Commit(error);
}

bool ReadLightGroupExr(const std::string &path, LightGroupImage *out, std::string *error) {
  return ReadLightGroupExr(path, out, error, ExrReadOptions{}, nullptr);
}

bool ReadLightGroupExr(const std::string &path, LightGroupImage *out, std::string *error,
                       const ExrReadOptions &options, LightGroupExrInfo *info) {
  auto fail = [&](const std::string &why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  ExrInput in;
  std::string why;
  if (!OpenExr(path, &in, &why)) return fail(why);
  const Imf::Header &spec = in.Header();
  const int W = in.width, H = in.height;

  std::map<std::string, int> channel;
  for (size_t c = 0; c < in.channels.size(); ++c) channel[in.channels[c]] = int(c);

  LightGroupExrInfo meta;
  meta.writtenByLsc = ExrString(spec, "lsc:format") == kFormatTag;
  meta.sceneHash = ExrString(spec, "lsc:sceneHash");

  // Groups: from the metadata, or every layer with R, G, B channels.
  std::vector<LightGroup> groups;
  std::vector<std::string> names = ExrStrings(spec, "lsc:groups");
  if (!names.empty()) {
    std::vector<std::string> lights = ExrStrings(spec, "lsc:groupLights");
    for (size_t g = 0; g < names.size(); ++g) {
      LightGroup lg;
      lg.name = names[g];
      if (g < lights.size()) lg.lights = SplitInts(lights[g]);
      groups.push_back(std::move(lg));
    }
  } else {
    std::vector<std::string> order;
    std::map<std::string, int> mask;  // layer -> bit set of R, G, B present
    for (const std::string &n : in.channels) {
      size_t dot = n.find_last_of('.');
      if (dot == std::string::npos || dot == 0) continue;
      std::string layer = n.substr(0, dot), comp = n.substr(dot + 1);
      int bit = comp == "R" ? 1 : comp == "G" ? 2 : comp == "B" ? 4 : 0;
      if (!bit) continue;
      if (!mask.count(layer)) order.push_back(layer);
      mask[layer] |= bit;
    }
    for (const std::string &layer : order) {
      if (mask[layer] != 7) {
        std::string missing;
        for (int c = 0; c < 3; ++c)
          if (!(mask[layer] & (1 << c))) missing += (missing.empty() ? "" : ", ") + layer + "." + kRGB[c];
        return fail("layer \"" + layer + "\" is incomplete: missing channel " + missing);
      }
      LightGroup lg;
      lg.name = layer;
      groups.push_back(std::move(lg));
    }
  }
  if (groups.empty())
    return fail("no light-group layers (expected channels \"<group>.R\", \"<group>.G\", \"<group>.B\")");

  // Which channel of the file feeds each (half, group, component).
  bool withHalves = options.readHalves && ExrInt(spec, "lsc:halves", 1) == 2;
  const int NH = withHalves ? 2 : 1;
  const int G = int(groups.size());
  std::vector<int> src(size_t(NH) * size_t(G) * 3);
  for (int h = 0; h < NH; ++h)
    for (int g = 0; g < G; ++g)
      for (int c = 0; c < 3; ++c) {
        std::string n = (withHalves ? std::string(kHalfPrefix[h]) : std::string()) + groups[size_t(g)].name + "." + kRGB[c];
        auto it = channel.find(n);
        if (it == channel.end()) return fail("missing channel \"" + n + "\" (listed in lsc:groups / lsc:halves)");
        src[(size_t(h) * size_t(G) + size_t(g)) * 3 + size_t(c)] = it->second;
      }

  // Per-half weights: spp, or 1 when the halves are equal (exact values).
  std::vector<int64_t> halfSpp;
  if (withHalves) {
    halfSpp = ExrInts(spec, "lsc:halfSpp");
    if (halfSpp.size() != 2) halfSpp = DefaultHalfSamples(ExrInt(spec, "lsc:spp", 0));
  } else {
    halfSpp = {int64_t(ExrInt(spec, "lsc:spp", 0))};
  }
  std::vector<float> halfWeight(size_t(NH), 1.f);
  if (NH == 2 && halfSpp[0] > 0 && halfSpp[1] > 0 && halfSpp[0] != halfSpp[1])
    for (int h = 0; h < 2; ++h) halfWeight[size_t(h)] = float(halfSpp[size_t(h)]);

  LightGroupImage img(W, H, std::move(groups), NH);
  img.fullWidth = in.displayWindow.max.x - in.displayWindow.min.x + 1;
  img.fullHeight = in.displayWindow.max.y - in.displayWindow.min.y + 1;
  img.originX = in.dataWindow.min.x - in.displayWindow.min.x;
  img.originY = in.dataWindow.min.y - in.displayWindow.min.y;
  img.samplesPerPixel = ExrInt(spec, "lsc:spp", 0);
  img.seed = std::strtoull(ExrString(spec, "lsc:seed").c_str(), nullptr, 10);
  for (int h = 0; h < NH; ++h) std::fill_n(img.Weight(h), img.NumPixels(), halfWeight[size_t(h)]);

  std::vector<int64_t> badCount(size_t(NH) * size_t(G), 0);
  std::vector<float> buf;
  const size_t C = in.channels.size();
  const int rows = ChunkRows(size_t(W) * C * sizeof(float), H);
  for (int y0 = 0; y0 < H; y0 += rows) {
    const int y1 = std::min(H, y0 + rows);
    if (!ReadRows(&in, y0, y1, &buf, &why)) return fail(why);
    const size_t p0 = size_t(y0) * size_t(W), np = size_t(y1 - y0) * size_t(W);
    for (size_t b0 = 0; b0 < np; b0 += kPixelBlock) {  // blocks: see WriteLightGroupExr
      const size_t b1 = std::min(np, b0 + kPixelBlock);
      for (int h = 0; h < NH; ++h)
        for (int g = 0; g < G; ++g) {
          const int *s = &src[(size_t(h) * size_t(G) + size_t(g)) * 3];
          float *dst = img.Sum(h, g) + p0 * 3;
          const float w = halfWeight[size_t(h)];
          int64_t &bad = badCount[size_t(h) * size_t(G) + size_t(g)];
          for (size_t i = b0; i < b1; ++i)
            for (int c = 0; c < 3; ++c) {
              float v = buf[i * C + size_t(s[c])];
              if (!std::isfinite(v)) {
                ++bad;
                v = 0.f;
              }
              dst[i * 3 + size_t(c)] = w == 1.f ? v : v * w;
            }
        }
    }
  }
  int64_t totalBad = 0;
  for (int64_t b : badCount) totalBad += b;
  if (totalBad > 0 && !options.replaceNonFinite) {
    for (int h = 0; h < NH; ++h)
      for (int g = 0; g < G; ++g)
        if (int64_t b = badCount[size_t(h) * size_t(G) + size_t(g)]) {
          std::string layer = (NH == 2 ? std::string(kHalfPrefix[h]) : std::string()) + img.Groups()[size_t(g)].name;
          return fail("layer \"" + layer + "\" has " + std::to_string(b) + " NaN/Inf values (" +
                      std::to_string(totalBad) + " in all layers)");
        }
  }
  meta.nonFiniteReplaced = totalBad;
  meta.halfSamples = halfSpp;
  if (info) *info = meta;
  *out = std::move(img);
  return true;
}

bool MergeLightGroupExrs(const std::vector<std::string> &inputs, const std::string &output, std::string *error,
                         const std::string &compression) {
  auto fail = [&](const std::string &who, const std::string &why) {
    if (error) *error = who + ": " + why;
    return false;
  };
  if (inputs.empty()) return fail(output, "no input files to merge");
  const size_t N = inputs.size();
  std::vector<ExrInput> in(N);
  for (size_t i = 0; i < N; ++i) {
    std::string why;
    if (!OpenExr(inputs[i], &in[i], &why)) return fail(inputs[i], why);
  }
  const ExrInput &i0 = in[0];
  const Imf::Header &s0 = i0.Header();
  const std::vector<std::string> groups0 = ExrStrings(s0, "lsc:groups");
  std::string sceneHash;
  for (size_t i = 0; i < N; ++i) {
    const Imf::Header &s = in[i].Header();
    if (in[i].dataWindow != i0.dataWindow || in[i].displayWindow != i0.displayWindow)
      return fail(inputs[i], "image windows differ from " + inputs[0]);
    if (in[i].channels != i0.channels) return fail(inputs[i], "channels differ from " + inputs[0]);
    if (ExrStrings(s, "lsc:groups") != groups0) return fail(inputs[i], "light groups differ from " + inputs[0]);
    if (ExrInt(s, "lsc:halves", 1) != ExrInt(s0, "lsc:halves", 1))
      return fail(inputs[i], "half-sample layers differ from " + inputs[0]);
    std::string h = ExrString(s, "lsc:sceneHash");
    if (!h.empty()) {
      if (!sceneHash.empty() && h != sceneHash)
        return fail(inputs[i], "scene hash \"" + h + "\" differs from \"" + sceneHash + "\": renders of different scenes");
      sceneHash = h;
    }
  }
  const bool halves = ExrInt(s0, "lsc:halves", 1) == 2;

  // Per input: weight of full channels, of halfA and of halfB channels.
  bool allSpp = true;
  for (const ExrInput &e : in) allSpp &= ExrInt(e.Header(), "lsc:spp", 0) > 0;
  std::vector<double> wFull(N), wHalf[2] = {std::vector<double>(N), std::vector<double>(N)};
  int64_t sppSum = 0, halfSum[2] = {0, 0}, merged = 0;
  std::string seeds;
  for (size_t i = 0; i < N; ++i) {
    const Imf::Header &s = in[i].Header();
    int64_t spp = ExrInt(s, "lsc:spp", 0);
    std::vector<int64_t> hs = ExrInts(s, "lsc:halfSpp");
    if (hs.size() != 2) hs = DefaultHalfSamples(spp);
    wFull[i] = allSpp ? double(spp) : 1.0;
    for (int h = 0; h < 2; ++h) wHalf[h][i] = allSpp && hs[size_t(h)] > 0 ? double(hs[size_t(h)]) : 1.0;
    sppSum += spp;
    halfSum[0] += hs[0];
    halfSum[1] += hs[1];
    merged += std::max(1, ExrInt(s, "lsc:mergedRenders", 1));
    seeds += std::string(i ? "+" : "") + ExrString(s, "lsc:seed", "0");
  }
  const size_t C = i0.channels.size();
  std::vector<int> cls(C, 0);  // 0 full, 1 halfA, 2 halfB
  if (halves)
    for (size_t c = 0; c < C; ++c) {
      const std::string &n = i0.channels[c];
      if (n.rfind(kHalfPrefix[0], 0) == 0) cls[c] = 1;
      else if (n.rfind(kHalfPrefix[1], 0) == 0) cls[c] = 2;
    }

  // Same windows and pixel types as the first input.
  Imf::Header header(i0.displayWindow, i0.dataWindow);
  std::string why;
  if (!SetExrCompression(&header, compression, &why)) return fail(output, why);
  SetExrString(&header, "lsc:format", kFormatTag);
  SetExrInt(&header, "lsc:spp", int(std::clamp<int64_t>(sppSum, 0, INT32_MAX)));
  SetExrString(&header, "lsc:seed", seeds);
  SetExrInt(&header, "lsc:halves", halves ? 2 : 1);
  SetExrInt(&header, "lsc:mergedRenders", int(merged));
  if (!sceneHash.empty()) SetExrString(&header, "lsc:sceneHash", sceneHash);
  SetExrStrings(&header, "lsc:groups", groups0);
  SetExrStrings(&header, "lsc:groupLights", ExrStrings(s0, "lsc:groupLights"));
  if (halves) SetExrInts(&header, "lsc:halfSpp", {halfSum[0], halfSum[1]});

  const int W = i0.width, H = i0.height;
  const int rows = ChunkRows(size_t(W) * C * (sizeof(double) + sizeof(float) * (N + 1)), H);
  std::vector<double> acc;
  std::vector<float> buf;
  double wTotal[3] = {0, 0, 0};
  for (size_t i = 0; i < N; ++i) {
    wTotal[0] += wFull[i];
    wTotal[1] += wHalf[0][i];
    wTotal[2] += wHalf[1][i];
  }
  std::string failedInput;
  auto fill = [&](int y0, int y1, float *outBuf, std::string *fillWhy) {
    const size_t nv = size_t(y1 - y0) * size_t(W) * C;
    acc.assign(nv, 0.0);
    for (size_t i = 0; i < N; ++i) {
      if (!ReadRows(&in[i], y0, y1, &buf, fillWhy)) {
        failedInput = inputs[i];
        return false;
      }
      const double w[3] = {wFull[i], wHalf[0][i], wHalf[1][i]};
      for (size_t k = 0; k < nv; ++k) acc[k] += double(buf[k]) * w[cls[k % C]];
    }
    for (size_t k = 0; k < nv; ++k) outBuf[k] = float(acc[k] / wTotal[cls[k % C]]);
    return true;
  };
  AtomicFile af(output);
  if (!WriteExrRows(af.TempPath(), header, i0.channels, i0.types, rows, fill, &why))
    return fail(failedInput.empty() ? output : failedInput, why);
  return af.Commit(error);
}

}  // namespace lsc
