#include "image/light_group_exr.h"

#include <ImfChannelList.h>
#include <ImfIO.h>
#include <ImfOutputFile.h>
#include <ImfStdIO.h>
#include <ImfStringAttribute.h>
#include <half.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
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

// OpenEXR output kept in memory (the compression probe).
class MemoryOStream : public Imf::OStream {
 public:
  MemoryOStream() : Imf::OStream("(compression probe)") {}
  void write(const char c[], int n) override {
    if (n <= 0) return;
    if (pos_ + uint64_t(n) > data_.size()) data_.resize(size_t(pos_) + size_t(n));
    std::memcpy(data_.data() + pos_, c, size_t(n));
    pos_ += uint64_t(n);
  }
  uint64_t tellp() override { return pos_; }
  void seekp(uint64_t pos) override { pos_ = pos; }
  uint64_t Size() const { return data_.size(); }

 private:
  std::vector<char> data_;
  uint64_t pos_ = 0;
};

// An EXR being written row chunk by row chunk, in increasing y: Open()
// writes the header (channels in the order of `names`), Buffer() is one
// chunk of interleaved float rows to fill, Write(n) stores its first n rows.
// OpenEXR converts pixel types only when reading, so half channels are
// converted here into a second, half-sized buffer; UINT channels are stored
// as float. Finish() writes the offset table and checks the file.
//
// With automatic compression (kExrCompressionAuto) Open() creates the file
// but writes nothing; Begin(rows) chooses the compression from some rows
// placed in Buffer() (ChooseCompression) and writes the header. Write()
// begins with the rows it is given when Begin was not called.
class ExrRowWriter {
 public:
  bool Open(const std::string &path, Imf::Header header, const std::vector<std::string> &names,
            const std::vector<Imf::PixelType> &types, int rowsPerChunk, bool autoCompression, std::string *why) {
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
      buf_.assign(size_t(rowsPerChunk_) * size_t(W_) * size_t(C_), 0.f);
      halfBuf_.resize(size_t(rowsPerChunk_) * size_t(W_) * size_t(numHalf_));
      if (autoCompression) {
        // The file now, so that a path that cannot be written fails here.
        stream_ = std::make_unique<Imf::StdOFStream>(path.c_str());
        header_ = std::move(header);
      } else {
        out_ = std::make_unique<Imf::OutputFile>(path.c_str(), header);
      }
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
  bool Begun() const { return out_ != nullptr; }
  // Chooses the compression from the Buffer()'s rows `rows` (indices
  // below RowsPerChunk()) and writes the header.
  bool Begin(const std::vector<int> &rows, std::string *why) {
    if (out_) return true;
    try {
      const size_t rowFloats = size_t(W_) * size_t(C_);
      std::vector<float> probe(rows.size() * rowFloats);
      for (size_t j = 0; j < rows.size(); ++j)
        std::copy_n(buf_.data() + size_t(rows[j]) * rowFloats, rowFloats, probe.data() + j * rowFloats);
      std::string compression = ChooseCompression(probe.data(), int(rows.size()));
      if (!SetExrCompression(&header_, compression, why)) return false;
      out_ = std::make_unique<Imf::OutputFile>(*stream_, header_);
      return true;
    } catch (const std::exception &e) {
      *why = e.what();
      return false;
    }
  }
  bool Write(int n, std::string *why) {
    if (!out_ && n > 0 && n <= rowsPerChunk_) {
      // Begin was not called: up to ProbeRowCount of these rows.
      const int k = ProbeRowCount(n);
      std::vector<int> rows(static_cast<size_t>(k));
      for (int j = 0; j < k; ++j) rows[size_t(j)] = int((int64_t(2 * j + 1) * n) / (2 * k));
      if (!Begin(rows, why)) return false;
    }
    try {
      if (!out_ || n < 0 || n > rowsPerChunk_ || nextRow_ + n > H_) {
        *why = "internal error: EXR rows written out of range";
        return false;
      }
      out_->setFrameBuffer(Rows(buf_.data(), halfBuf_.data(), n, dw_.min.y + nextRow_));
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
      out_.reset();     // the destructor writes the offset table (errors swallowed; checked below)
      stream_.reset();  // closes the file (automatic compression)
    } catch (const std::exception &e) {
      *why = e.what();
      return false;
    }
    return ExrFileIsComplete(path_, why);
  }

  // Rows the compression probe reads out of n.
  static int ProbeRowCount(int n) { return std::min(n, std::max(kProbeMinRows, (n + kProbeEvery - 1) / kProbeEvery)); }

 private:
  static constexpr int kProbeMinRows = 4, kProbeEvery = 32;

  // A frame buffer for n interleaved float rows at absolute row y: half
  // channels converted into `halves` (n rows of numHalf_ values per pixel).
  Imf::FrameBuffer Rows(const float *rows, Imath::half *halves, int n, int y) const {
    const size_t np = size_t(n) * size_t(W_);
    if (numHalf_ > 0)
      for (size_t p = 0; p < np; ++p)
        for (int c = 0; c < C_; ++c)
          if (int hc = halfIndex_[size_t(c)]; hc >= 0)
            halves[p * size_t(numHalf_) + size_t(hc)] = Imath::half(rows[p * size_t(C_) + size_t(c)]);
    Imf::FrameBuffer fb;
    const size_t halfStride = sizeof(Imath::half) * size_t(numHalf_);
    for (int c = 0; c < C_; ++c) {
      if (int hc = halfIndex_[size_t(c)]; hc >= 0)
        fb.insert(names_[size_t(c)], Imf::Slice::Make(Imf::HALF, halves + hc, Imath::V2i(dw_.min.x, y), W_, 1,
                                                      halfStride, halfStride * size_t(W_)));
      else fb.insert(names_[size_t(c)], InterleavedFloatSlice(const_cast<float *>(rows), dw_, y, C_, c));
    }
    return fb;
  }

  // kExrCompression if it makes the n rows (interleaved float, as in
  // Buffer()) at least kExrAutoMinSaving smaller, else "none": lossless
  // compression of render noise in float mantissas saves little and costs
  // ~25 ns per byte (zlib, one thread), more than writing the byte.
  std::string ChooseCompression(const float *rows, int n) const {
    if (n <= 0) return kExrCompression;
    Imf::Header h = header_;
    h.dataWindow() = Imath::Box2i(Imath::V2i(dw_.min.x, dw_.min.y), Imath::V2i(dw_.max.x, dw_.min.y + n - 1));
    std::string why;
    if (!SetExrCompression(&h, kExrCompression, &why)) return kExrCompression;
    std::vector<Imath::half> halves(size_t(n) * size_t(W_) * size_t(numHalf_));
    MemoryOStream mem;
    uint64_t headerBytes = 0;
    {
      Imf::OutputFile probe(mem, h);
      headerBytes = mem.tellp();  // header and offset table
      probe.setFrameBuffer(Rows(rows, halves.data(), n, dw_.min.y));
      probe.writePixels(n);
    }
    const uint64_t blocks = uint64_t(n);  // zips: one row per block, each with 8 bytes of y and size
    const uint64_t compressed = mem.Size() - headerBytes - 8 * blocks;
    const uint64_t raw = uint64_t(n) * uint64_t(W_) * (uint64_t(C_ - numHalf_) * 4 + uint64_t(numHalf_) * 2);
    return double(compressed) <= (1.0 - kExrAutoMinSaving) * double(raw) ? kExrCompression : "none";
  }

  std::string path_;
  std::unique_ptr<Imf::StdOFStream> stream_;  // automatic compression: the file, until Begin
  Imf::Header header_;                        // automatic compression: the header, until Begin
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
                  const std::vector<Imf::PixelType> &types, int rowsPerChunk, bool autoCompression, Fill &&fill,
                  std::string *why) {
  ExrRowWriter w;
  if (!w.Open(path, std::move(header), names, types, rowsPerChunk, autoCompression, why)) return false;
  for (int y0 = 0; y0 < w.Height(); y0 += w.RowsPerChunk()) {
    const int y1 = std::min(w.Height(), y0 + w.RowsPerChunk());
    if (!fill(y0, y1, w.Buffer(), why) || !w.Write(y1 - y0, why)) return false;
  }
  return w.Finish(why);
}

}  // namespace

// A part's accumulator channels after R, G, B, per half h (X = A, B):
// sumX.<group>.R/G/B, weightX, then with splats splatX.<group>.R/G/B.
const char *const kSumPrefix[2] = {"sumA.", "sumB."};
const char *const kWeightName[2] = {"weightA", "weightB"};
const char *const kSplatPrefix[2] = {"splatA.", "splatB."};

std::vector<std::string> PartialChannels(const LightGroupImage &shape) {
  std::vector<std::string> names;
  for (int h = 0; h < shape.NumHalves() && h < 2; ++h) {
    for (const LightGroup &lg : shape.Groups())
      for (const char *c : kRGB) names.push_back(kSumPrefix[h] + lg.name + "." + c);
    names.push_back(kWeightName[h]);
    if (shape.HasSplats())
      for (const LightGroup &lg : shape.Groups())
        for (const char *c : kRGB) names.push_back(kSplatPrefix[h] + lg.name + "." + c);
  }
  return names;
}
// Channels per half in that layout.
int PartialHalfChannels(int groups, bool splats) { return 3 * groups + 1 + (splats ? 3 * groups : 0); }

// Floats as text that reads back to the same bits ("%.9g").
std::string FormatFloats(const std::vector<float> &v) {
  std::string s;
  char buf[32];
  for (size_t i = 0; i < v.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.9g", double(v[i]));
    if (i) s += ' ';
    s += buf;
  }
  return s;
}
std::vector<float> ParseFloats(const std::string &s) {
  std::vector<float> out;
  std::istringstream in(s);
  double v;
  while (in >> v) out.push_back(float(v));
  return out;
}

// The light-group EXR of WriteLightGroupExr, streamed: the header (channels,
// metadata) from the image's shape, then rows converted from a
// LightGroupImage's accumulators chunk by chunk.
struct LightGroupExrStream::Impl {
  std::unique_ptr<AtomicFile> file;
  ExrRowWriter writer;
  int W = 0, H = 0, G = 0, NH = 1, C = 0;
  bool groups = false, halves = false;
  bool partial = false, splats = false;  // a part's accumulators (PartialChannels)
  double previewSplatScale[2] = {0, 0};  // a part's preview: splats as if the part were the whole render
  std::vector<double> wsum;
  std::string path;
  // Pixels [p0, p0 + np) of `image` as the file's interleaved float rows.
  void FillRows(const LightGroupImage &image, size_t p0, size_t np, float *buf);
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
  const bool partial = shape.part.IsPartial();
  // A part keeps every group and half: they are what the merge adds up.
  const bool groups = (options.writeGroups || partial) && G > 0;
  const bool halves = groups && (options.writeHalves || partial) && shape.NumHalves() == 2;
  if (partial && G == 0) return fail("a partial render needs light groups to store");

  // Channel list: beauty, groups, halves (a part: beauty, then its accumulators).
  std::vector<std::string> names = {"R", "G", "B"};
  if (partial) {
    for (const std::string &n : PartialChannels(shape)) names.push_back(n);
  } else if (groups)
    for (int g = 0; g < G; ++g) {
      if (shape.Groups()[size_t(g)].name.empty()) return fail("light group " + std::to_string(g) + " has no name");
      for (const char *c : kRGB) names.push_back(shape.Groups()[size_t(g)].name + "." + c);
    }
  if (halves && !partial)
    for (int h = 0; h < 2; ++h)
      for (int g = 0; g < G; ++g)
        for (const char *c : kRGB) names.push_back(kHalfPrefix[h] + shape.Groups()[size_t(g)].name + "." + c);
  for (const LightGroup &lg : shape.Groups())
    if (lg.name.empty()) return fail("a light group has no name");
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
  const bool autoCompression = options.compression == kExrCompressionAuto;
  if (!autoCompression && !SetExrCompression(&header, options.compression, &why)) return fail(why);
  SetExrString(&header, "lsc:format", kFormatTag);
  SetExrInt(&header, "lsc:spp", int(std::clamp<int64_t>(shape.samplesPerPixel, 0, INT32_MAX)));
  SetExrString(&header, "lsc:seed", std::to_string(shape.seed));
  SetExrInt(&header, "lsc:halves", halves ? 2 : 1);
  if (!options.sceneHash.empty()) SetExrString(&header, "lsc:sceneHash", options.sceneHash);
  if (!options.integrator.empty()) SetExrString(&header, "lsc:integrator", options.integrator);
  if (!options.settings.empty()) SetExrString(&header, "lsc:settings", options.settings);
  if (partial) {
    SetExrString(&header, "lsc:sampleRanges", FormatRanges(shape.part.ranges));
    SetExrString(&header, "lsc:rangeUnit", shape.part.unit);
    SetExrString(&header, "lsc:rangeTotal", std::to_string(shape.part.total));
    if (shape.HasSplats()) SetExrString(&header, "lsc:splatScale", FormatFloats(shape.splatScale));
  }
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
  m.partial = partial;
  m.splats = partial && shape.HasSplats();
  if (m.splats) {
    // The preview shows the part as a render of its own units: its splats
    // count for total / covered as many (they were scaled for the whole).
    const double f = shape.part.Covered() > 0 ? double(shape.part.total) / double(shape.part.Covered()) : 0;
    for (int h = 0; h < shape.NumHalves() && h < 2; ++h)
      m.previewSplatScale[h] = f * (size_t(h) < shape.splatScale.size() ? shape.splatScale[size_t(h)] : 0.f);
  }
  const int rows = ChunkRows(size_t(W) * size_t(C) * sizeof(float), H);
  m.wsum.resize(size_t(rows) * size_t(W));
  m.file = std::make_unique<AtomicFile>(path);
  if (!m.writer.Open(m.file->TempPath(), header, names, types, rows, autoCompression, &why)) return fail(why);
  return true;
}

int LightGroupExrStream::NextRow() const { return impl_ ? impl_->writer.NextRow() : 0; }

void LightGroupExrStream::Impl::FillRows(const LightGroupImage &image, size_t p0, size_t np, float *buf) {
  const Impl &m = *this;
  const int G = m.G, NH = m.NH, C = m.C;
  if (m.partial) {
    // The accumulators as they are, and a preview beauty: the part as a
    // render of its own units.
    const int HC = PartialHalfChannels(G, m.splats);
    for (size_t i = 0; i < np; ++i) {
      float *px = &buf[i * size_t(C)];
      double w = 0, beauty[3] = {0, 0, 0};
      for (int h = 0; h < NH; ++h) w += image.Weight(h)[p0 + i];
      for (int h = 0; h < NH; ++h) {
        float *dst = px + 3 + size_t(h) * size_t(HC);
        const double wh = image.Weight(h)[p0 + i];
        for (int g = 0; g < G; ++g) {
          const float *sum = image.Sum(h, g) + (p0 + i) * 3;
          for (int c = 0; c < 3; ++c) {
            dst[3 * g + c] = sum[c];
            beauty[c] += sum[c];
          }
          if (m.splats) {
            const float *sp = image.Splat(h, g) + (p0 + i) * 3;
            for (int c = 0; c < 3; ++c) {
              dst[3 * G + 1 + 3 * g + c] = sp[c];
              beauty[c] += wh * m.previewSplatScale[h] * sp[c];
            }
          }
        }
        dst[3 * G] = float(wh);
      }
      for (int c = 0; c < 3; ++c) px[c] = w != 0 ? float(beauty[c] / w) : 0.f;
    }
    return;
  }
  const bool groups = m.groups, halves = m.halves;
  std::fill(buf, buf + ptrdiff_t(np * size_t(C)), 0.f);
  std::vector<double> &wsum = this->wsum;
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
          r += s[0];
          gg += s[1];
          b += s[2];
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
}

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
      numRows < 0 || firstRow + numRows > image.Height() || m.writer.NextRow() + numRows > m.H ||
      (m.splats && !image.HasSplats()))
    return fail("internal error: rows appended do not match the image being written");
  const size_t W = size_t(m.W), C = size_t(m.C);
  std::string why;
  if (!m.writer.Begun() && numRows > 0) {
    // Automatic compression: chosen from rows spread over these (the whole
    // image, or a banded render's first band).
    const int k = std::min(ExrRowWriter::ProbeRowCount(numRows), m.writer.RowsPerChunk());
    std::vector<int> rows(static_cast<size_t>(k));
    for (int j = 0; j < k; ++j) {
      const int r = int((int64_t(2 * j + 1) * numRows) / (2 * k));
      m.FillRows(image, size_t(firstRow + r) * W, W, m.writer.Buffer() + size_t(j) * W * C);
      rows[size_t(j)] = j;
    }
    if (!m.writer.Begin(rows, &why)) return fail(why);
  }
  for (int r0 = 0; r0 < numRows; r0 += m.writer.RowsPerChunk()) {
    const int r1 = std::min(numRows, r0 + m.writer.RowsPerChunk());
    m.FillRows(image, size_t(firstRow + r0) * W, size_t(r1 - r0) * W, m.writer.Buffer());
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

  if (std::string ranges = ExrString(spec, "lsc:sampleRanges"); !ranges.empty())
    return fail("a partial render (" + ExrString(spec, "lsc:rangeUnit", "units") + " " + ranges + " of " +
                ExrString(spec, "lsc:rangeTotal", "?") +
                ", --sample-range): merge the parts with lsc-pbrt --merge OUT.exr PART.exr... first");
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
  const bool autoCompression = compression == kExrCompressionAuto;
  if (!autoCompression && !SetExrCompression(&header, compression, &why)) return fail(output, why);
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
  if (!WriteExrRows(af.TempPath(), header, i0.channels, i0.types, rows, autoCompression, fill, &why))
    return fail(failedInput.empty() ? output : failedInput, why);
  return af.Commit(error);
}

namespace {

// What a part's header says, as text, for the checks that the parts of a
// merge belong to one render.
std::string AttributeText(const Imf::Header &h, const char *name) {
  const Imf::Attribute *a = h.findTypedAttribute<Imf::StringAttribute>(name);
  if (a) return ExrString(h, name);
  std::vector<std::string> strings = ExrStrings(h, name);
  if (!strings.empty()) {
    std::string s;
    for (size_t i = 0; i < strings.size(); ++i) s += (i ? "|" : "") + strings[i];
    return s;
  }
  std::vector<int64_t> ints = ExrInts(h, name);
  std::string s;
  for (size_t i = 0; i < ints.size(); ++i) s += (i ? " " : "") + std::to_string(ints[i]);
  return s;
}

std::string WindowText(const Imath::Box2i &b) {
  return "(" + std::to_string(b.min.x) + "," + std::to_string(b.min.y) + ")-(" + std::to_string(b.max.x) + "," +
         std::to_string(b.max.y) + ")";
}

}  // namespace

bool MergePartialExrs(const std::vector<std::string> &inputs, const std::string &output,
                      const PartialMergeOptions &options, PartialMergeReport *report, std::string *error) {
  auto fail = [&](const std::string &who, const std::string &why) {
    if (error) *error = who + ": " + why;
    return false;
  };
  if (inputs.empty()) return fail(output, "no partial renders to merge");
  const size_t N = inputs.size();
  std::vector<ExrInput> in(N);
  std::vector<std::vector<SampleRange>> ranges(N);
  for (size_t i = 0; i < N; ++i) {
    std::string why;
    if (!OpenExr(inputs[i], &in[i], &why)) return fail(inputs[i], why);
    const Imf::Header &h = in[i].Header();
    const std::string r = ExrString(h, "lsc:sampleRanges");
    if (r.empty())
      return fail(inputs[i], ExrString(h, "lsc:format") == kFormatTag
                                 ? "not a partial render (no lsc:sampleRanges): only parts written with "
                                   "--sample-range can be merged exactly"
                                 : "not a light-group EXR written by lsc-pbrt --sample-range");
    if (!ParseRanges(r, &ranges[i])) return fail(inputs[i], "malformed lsc:sampleRanges \"" + r + "\"");
  }

  // Same render: scene, settings, seed, sample count, groups, windows, layout.
  const Imf::Header &h0 = in[0].Header();
  static const struct {
    const char *name, *what;
  } kSame[] = {{"lsc:sceneHash", "another scene (its SceneDescription hash differs)"},
               {"lsc:integrator", "another integrator"},
               {"lsc:settings", "other render settings"},
               {"lsc:seed", "another seed"},
               {"lsc:spp", "another sample count"},
               {"lsc:halfSpp", "other half-sample counts"},
               {"lsc:rangeUnit", "another split unit"},
               {"lsc:rangeTotal", "another total of units"},
               {"lsc:groups", "other light groups"},
               {"lsc:groupLights", "other lights in its groups"},
               {"lsc:halves", "another number of half-sample sets"},
               {"lsc:splatScale", "another splat scale"}};
  for (size_t i = 1; i < N; ++i) {
    const Imf::Header &h = in[i].Header();
    for (const auto &k : kSame) {
      std::string a = AttributeText(h0, k.name), b = AttributeText(h, k.name);
      if (a != b)
        return fail(inputs[i], std::string("a part of ") + k.what + " than " + inputs[0] + " (" + k.name + " \"" + b +
                                   "\" vs \"" + a + "\")");
    }
    if (in[i].displayWindow != in[0].displayWindow || in[i].dataWindow != in[0].dataWindow)
      return fail(inputs[i], "image windows " + WindowText(in[i].displayWindow) + " / " + WindowText(in[i].dataWindow) +
                                 " differ from " + inputs[0] + "'s " + WindowText(in[0].displayWindow) + " / " +
                                 WindowText(in[0].dataWindow) + " (another resolution or crop window)");
    if (in[i].channels != in[0].channels) return fail(inputs[i], "channels differ from " + inputs[0]);
  }
  if (ExrString(h0, "lsc:sceneHash").empty())
    return fail(inputs[0], "no lsc:sceneHash: cannot tell which scene the part belongs to");

  // Ranges: disjoint, and (unless allowed) covering every unit.
  RenderPart part;
  part.unit = ExrString(h0, "lsc:rangeUnit", "samples");
  part.total = std::strtoll(ExrString(h0, "lsc:rangeTotal", "0").c_str(), nullptr, 10);
  struct Owned {
    SampleRange r;
    size_t input;
  };
  std::vector<Owned> owned;
  for (size_t i = 0; i < N; ++i)
    for (const SampleRange &r : ranges[i]) {
      if (r.end > part.total)
        return fail(inputs[i], part.unit + " " + FormatRanges({r}) + " lie outside the render's 0:" +
                                   std::to_string(part.total));
      owned.push_back({r, i});
    }
  std::sort(owned.begin(), owned.end(), [](const Owned &a, const Owned &b) {
    return a.r.begin != b.r.begin ? a.r.begin < b.r.begin : a.r.end < b.r.end;
  });
  for (size_t k = 1; k < owned.size(); ++k)
    for (size_t j = 0; j < k; ++j) {
      const Owned &a = owned[j], &b = owned[k];
      if (a.r.Size() > 0 && b.r.Size() > 0 && b.r.begin < a.r.end)
        return fail(inputs[b.input], part.unit + " " + FormatRanges({b.r}) + " overlap " + part.unit + " " +
                                         FormatRanges({a.r}) + " of " + inputs[a.input] +
                                         (a.input == b.input ? "" : " (the same part twice, or parts of two splits?)"));
    }
  for (const Owned &o : owned) part.ranges.push_back(o.r);
  part.ranges = NormalizeRanges(part.ranges);
  const std::vector<SampleRange> missing = part.Missing();
  if (report) {
    report->part = part;
    report->missing = missing;
    report->complete = missing.empty();
  }
  if (!missing.empty() && !options.allowIncomplete)
    return fail(output, "missing " + part.unit + " " + FormatRanges(missing) + " of 0:" + std::to_string(part.total) +
                            " (the parts cover " + FormatRanges(part.ranges) +
                            "); render them with --sample-range, or pass --merge-incomplete to write a partial merge");

  // The merged image's shape and metadata: the first part's.
  const int W = in[0].width, H = in[0].height;
  const int NH = ExrInt(h0, "lsc:halves", 1) == 2 ? 2 : 1;
  std::vector<LightGroup> groups;
  {
    std::vector<std::string> names = ExrStrings(h0, "lsc:groups"), lights = ExrStrings(h0, "lsc:groupLights");
    for (size_t g = 0; g < names.size(); ++g) groups.push_back({names[g], g < lights.size() ? SplitInts(lights[g]) : std::vector<int>{}});
  }
  const int G = int(groups.size());
  if (G == 0) return fail(inputs[0], "no light groups (lsc:groups)");
  const bool splats = !ExrString(h0, "lsc:splatScale").empty();
  LightGroupImage shape(W, 0, groups, NH);
  shape.fullWidth = in[0].displayWindow.max.x - in[0].displayWindow.min.x + 1;
  shape.fullHeight = in[0].displayWindow.max.y - in[0].displayWindow.min.y + 1;
  shape.originX = in[0].dataWindow.min.x - in[0].displayWindow.min.x;
  shape.originY = in[0].dataWindow.min.y - in[0].displayWindow.min.y;
  shape.samplesPerPixel = ExrInt(h0, "lsc:spp", 0);
  shape.seed = std::strtoull(ExrString(h0, "lsc:seed").c_str(), nullptr, 10);
  if (splats) {
    shape.AllocateSplats();
    shape.splatScale = ParseFloats(ExrString(h0, "lsc:splatScale"));
    shape.splatScale.resize(size_t(NH), 0.f);
  }
  if (!missing.empty()) shape.part = part;
  ExrWriteOptions wo;
  wo.compression = options.compression;
  wo.sceneHash = ExrString(h0, "lsc:sceneHash");
  wo.integrator = ExrString(h0, "lsc:integrator");
  wo.settings = ExrString(h0, "lsc:settings");
  // The parts' render asked for the beauty alone (lsc-pbrt --lightgroups off).
  wo.writeGroups = (" " + wo.settings + " ").find(" lightgroups=off ") == std::string::npos;
  if (NH == 2) wo.halfSamples = ExrInts(h0, "lsc:halfSpp");

  // Where each accumulator is in a part's channels (all parts have the same).
  const size_t C = in[0].channels.size();
  std::map<std::string, size_t> channel;
  for (size_t c = 0; c < C; ++c) channel[in[0].channels[c]] = c;
  std::vector<size_t> sumCh(size_t(NH) * size_t(G) * 3), weightCh(static_cast<size_t>(NH));
  std::vector<size_t> splatCh(splats ? sumCh.size() : 0);
  for (int h = 0; h < NH; ++h) {
    auto find = [&](const std::string &n, size_t *at) {
      auto it = channel.find(n);
      if (it == channel.end()) return false;
      *at = it->second;
      return true;
    };
    if (!find(kWeightName[h], &weightCh[size_t(h)])) return fail(inputs[0], std::string("missing channel ") + kWeightName[h]);
    for (int g = 0; g < G; ++g)
      for (int c = 0; c < 3; ++c) {
        const size_t k = (size_t(h) * size_t(G) + size_t(g)) * 3 + size_t(c);
        std::string n = kSumPrefix[h] + groups[size_t(g)].name + "." + kRGB[c];
        if (!find(n, &sumCh[k])) return fail(inputs[0], "missing channel " + n);
        if (splats) {
          n = kSplatPrefix[h] + groups[size_t(g)].name + "." + kRGB[c];
          if (!find(n, &splatCh[k])) return fail(inputs[0], "missing channel " + n);
        }
      }
  }

  // Parts in range order; every accumulator summed in double, then rounded
  // once to the film's float (see light_group_exr.h: exactness).
  std::vector<size_t> order;
  for (const Owned &o : owned)
    if (std::find(order.begin(), order.end(), o.input) == order.end()) order.push_back(o.input);
  LightGroupExrStream out;
  if (!out.Open(output, shape, H, error, wo)) return false;
  const int rows = ChunkRows(size_t(W) * C * sizeof(float) * 3, H);
  std::vector<float> buf;
  std::vector<double> acc;
  const size_t perPixel = size_t(NH) * (size_t(G) * 3 * (splats ? 2 : 1) + 1);
  for (int y0 = 0; y0 < H; y0 += rows) {
    const int y1 = std::min(H, y0 + rows);
    const size_t np = size_t(y1 - y0) * size_t(W);
    acc.assign(np * perPixel, 0.0);
    for (size_t i : order) {
      std::string why;
      if (!ReadRows(&in[i], y0, y1, &buf, &why)) return fail(inputs[i], why);
      for (size_t p = 0; p < np; ++p) {
        const float *px = &buf[p * C];
        double *a = &acc[p * perPixel];
        size_t k = 0;
        for (size_t c : sumCh) a[k++] += double(px[c]);
        for (size_t c : weightCh) a[k++] += double(px[c]);
        for (size_t c : splatCh) a[k++] += double(px[c]);
      }
    }
    LightGroupImage chunk = shape.EmptyLike(y1 - y0);
    const size_t nSum = sumCh.size();
    for (size_t p = 0; p < np; ++p) {
      const double *a = &acc[p * perPixel];
      for (int h = 0; h < NH; ++h) {
        chunk.Weight(h)[p] = float(a[nSum + size_t(h)]);
        for (int g = 0; g < G; ++g) {
          const size_t k = (size_t(h) * size_t(G) + size_t(g)) * 3;
          for (int c = 0; c < 3; ++c) {
            chunk.Sum(h, g)[p * 3 + size_t(c)] = float(a[k + size_t(c)]);
            if (splats) chunk.Splat(h, g)[p * 3 + size_t(c)] = float(a[nSum + size_t(NH) + k + size_t(c)]);
          }
        }
      }
    }
    if (missing.empty()) chunk.FoldSplats();  // the whole render: as its integrator folds them
    if (!out.Append(chunk, 0, chunk.Height(), error)) return false;
  }
  return out.Commit(error);
}

}  // namespace lsc
