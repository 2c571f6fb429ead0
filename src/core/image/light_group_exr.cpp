#include "image/light_group_exr.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include "util/atomic_file.h"

namespace lsc {
namespace OIIO = OIIO_NAMESPACE;
namespace {

constexpr const char *kFormatTag = "lightgroups-1";
constexpr size_t kChunkBytes = size_t(8) << 20;  // target size of one row chunk
constexpr size_t kPixelBlock = 64;                // pixels transposed at a time
const char *const kHalfPrefix[2] = {"halfA.", "halfB."};
const char *const kRGB[3] = {"R", "G", "B"};

std::string OiioError(const std::string &fallback) {
  std::string e = OIIO::geterror();
  return e.empty() ? fallback : e;
}

int ChunkRows(size_t bytesPerRow, int height) {
  size_t rows = std::max<size_t>(1, kChunkBytes / std::max<size_t>(1, bytesPerRow));
  // Multiples of 32 rows match OpenEXR's largest scanline block (PIZ, B44).
  if (rows >= 32) rows -= rows % 32;
  return int(std::min<size_t>(rows, size_t(height)));
}

std::vector<std::string> GetStringArray(const OIIO::ImageSpec &spec, const char *name) {
  std::vector<std::string> out;
  const OIIO::ParamValue *p = spec.find_attribute(name);
  if (!p || p->type().basetype != OIIO::TypeDesc::STRING) return out;
  int n = p->type().basevalues() * p->nvalues();
  const OIIO::ustring *s = static_cast<const OIIO::ustring *>(p->data());
  for (int i = 0; i < n; ++i) out.push_back(s[i].string());
  return out;
}

std::vector<int64_t> GetIntArray(const OIIO::ImageSpec &spec, const char *name) {
  std::vector<int64_t> out;
  const OIIO::ParamValue *p = spec.find_attribute(name);
  if (!p || p->type().basetype != OIIO::TypeDesc::INT) return out;
  int n = p->type().basevalues() * p->nvalues();
  const int *v = static_cast<const int *>(p->data());
  for (int i = 0; i < n; ++i) out.push_back(v[i]);
  return out;
}

void SetStringArray(OIIO::ImageSpec *spec, const char *name, const std::vector<std::string> &values) {
  if (values.empty()) return;
  std::vector<OIIO::ustring> u;
  for (const std::string &v : values) u.emplace_back(v);
  spec->attribute(name, OIIO::TypeDesc(OIIO::TypeDesc::STRING, int(u.size())), u.data());
}

void SetIntArray(OIIO::ImageSpec *spec, const char *name, const std::vector<int64_t> &values) {
  if (values.empty()) return;
  std::vector<int> v;
  for (int64_t x : values) v.push_back(int(std::clamp<int64_t>(x, 0, INT32_MAX)));
  spec->attribute(name, OIIO::TypeDesc(OIIO::TypeDesc::INT, int(v.size())), v.data());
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

// Reads rows [y0, y1) (relative to the data window) of all channels as
// float, from a scanline or tiled file.
bool ReadRows(OIIO::ImageInput *in, const OIIO::ImageSpec &spec, int y0, int y1, std::vector<float> *buf,
              std::vector<float> *scratch) {
  size_t rowValues = size_t(spec.width) * size_t(spec.nchannels);
  buf->resize(size_t(y1 - y0) * rowValues);
  if (spec.tile_width <= 0)
    return in->read_scanlines(0, 0, spec.y + y0, spec.y + y1, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT,
                              buf->data());
  int th = std::max(1, spec.tile_height);
  int t0 = (y0 / th) * th, t1 = std::min(spec.height, ((y1 + th - 1) / th) * th);
  scratch->resize(size_t(t1 - t0) * rowValues);
  if (!in->read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y + t0, spec.y + t1, spec.z, spec.z + 1, 0,
                      spec.nchannels, OIIO::TypeDesc::FLOAT, scratch->data()))
    return false;
  std::copy(scratch->begin() + ptrdiff_t(size_t(y0 - t0) * rowValues),
            scratch->begin() + ptrdiff_t(size_t(y1 - t0) * rowValues), buf->begin());
  return true;
}

bool OpenExr(const std::string &path, std::unique_ptr<OIIO::ImageInput> *in, std::string *why) {
  *in = OIIO::ImageInput::open(path);
  if (!*in) {
    *why = OiioError("cannot open");
    return false;
  }
  if (std::string((*in)->format_name()) != "openexr") {
    *why = std::string("not an OpenEXR file (it is read as ") + (*in)->format_name() + ")";
    return false;
  }
  const OIIO::ImageSpec &spec = (*in)->spec();
  if (spec.deep) {
    *why = "deep EXR files are not supported";
    return false;
  }
  if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0 || spec.depth > 1) {
    *why = "EXR has no pixels";
    return false;
  }
  return true;
}

}  // namespace

bool WriteLightGroupExr(const std::string &path, const LightGroupImage &image, std::string *error,
                        const ExrWriteOptions &options) {
  auto fail = [&](const std::string &why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  const int W = image.Width(), H = image.Height(), G = image.NumGroups();
  if (W <= 0 || H <= 0) return fail("cannot write an empty light-group image");
  if (image.NumHalves() != 1 && image.NumHalves() != 2)
    return fail("light-group image has " + std::to_string(image.NumHalves()) + " halves (expected 1 or 2)");
  const bool groups = options.writeGroups && G > 0;
  const bool halves = groups && options.writeHalves && image.NumHalves() == 2;

  // Channel list: beauty, groups, halves.
  std::vector<std::string> names = {"R", "G", "B"};
  if (groups)
    for (int g = 0; g < G; ++g) {
      if (image.Groups()[size_t(g)].name.empty()) return fail("light group " + std::to_string(g) + " has no name");
      for (const char *c : kRGB) names.push_back(image.Groups()[size_t(g)].name + "." + c);
    }
  if (halves)
    for (int h = 0; h < 2; ++h)
      for (int g = 0; g < G; ++g)
        for (const char *c : kRGB) names.push_back(kHalfPrefix[h] + image.Groups()[size_t(g)].name + "." + c);
  {
    std::set<std::string> seen;
    for (const std::string &n : names)
      if (!seen.insert(n).second) return fail("duplicate EXR channel \"" + n + "\" (light-group names clash)");
  }
  const int C = int(names.size());

  OIIO::ImageSpec spec(W, H, C, OIIO::TypeDesc::FLOAT);
  spec.channelnames = names;
  spec.alpha_channel = -1;
  if (options.halfFloatBeauty || options.halfFloatGroups) {
    spec.channelformats.assign(size_t(C), OIIO::TypeDesc::FLOAT);
    for (int c = 0; c < C; ++c)
      if (c < 3 ? options.halfFloatBeauty : options.halfFloatGroups) spec.channelformats[size_t(c)] = OIIO::TypeDesc::HALF;
  }
  spec.x = image.originX;
  spec.y = image.originY;
  spec.full_x = 0;
  spec.full_y = 0;
  spec.full_width = image.fullWidth > 0 ? image.fullWidth : W;
  spec.full_height = image.fullHeight > 0 ? image.fullHeight : H;
  spec.attribute("compression", options.compression);
  spec.attribute("lsc:format", kFormatTag);
  spec.attribute("lsc:spp", int(std::clamp<int64_t>(image.samplesPerPixel, 0, INT32_MAX)));
  spec.attribute("lsc:seed", std::to_string(image.seed));
  spec.attribute("lsc:halves", halves ? 2 : 1);
  if (!options.sceneHash.empty()) spec.attribute("lsc:sceneHash", options.sceneHash);
  if (groups) {
    std::vector<std::string> gn, gl;
    for (const LightGroup &lg : image.Groups()) {
      gn.push_back(lg.name);
      gl.push_back(JoinInts(lg.lights));
    }
    SetStringArray(&spec, "lsc:groups", gn);
    SetStringArray(&spec, "lsc:groupLights", gl);
  }
  if (halves) {
    std::vector<int64_t> hs = options.halfSamples.size() == 2 ? options.halfSamples
                                                               : DefaultHalfSamples(image.samplesPerPixel);
    SetIntArray(&spec, "lsc:halfSpp", hs);
  }

  auto out = OIIO::ImageOutput::create("openexr");
  if (!out) return fail(OiioError("OpenImageIO has no OpenEXR writer"));
  AtomicFile af(path);
  if (!out->open(af.TempPath(), spec)) {
    std::string e = out->geterror();
    return fail(e.empty() ? "cannot create file" : e);
  }

  const int NH = image.NumHalves();
  const int rows = ChunkRows(size_t(W) * size_t(C) * sizeof(float), H);
  std::vector<float> buf(size_t(rows) * size_t(W) * size_t(C));
  std::vector<double> wsum(size_t(rows) * size_t(W));
  bool ok = true;
  for (int y0 = 0; ok && y0 < H; y0 += rows) {
    const int y1 = std::min(H, y0 + rows);
    const size_t p0 = size_t(y0) * size_t(W), np = size_t(y1 - y0) * size_t(W);
    std::fill(buf.begin(), buf.begin() + ptrdiff_t(np * size_t(C)), 0.f);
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
    ok = out->write_scanlines(spec.y + y0, spec.y + y1, 0, OIIO::TypeDesc::FLOAT, buf.data());
  }
  std::string e = ok ? "" : out->geterror();
  if (!out->close() && ok) {
    ok = false;
    e = out->geterror();
  }
  if (!ok) return fail(e.empty() ? "write error" : e);
  return af.Commit(error);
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
  std::unique_ptr<OIIO::ImageInput> in;
  std::string why;
  if (!OpenExr(path, &in, &why)) return fail(why);
  const OIIO::ImageSpec spec = in->spec();
  const int W = spec.width, H = spec.height;

  std::map<std::string, int> channel;
  for (int c = 0; c < spec.nchannels; ++c) channel[spec.channelnames[size_t(c)]] = c;

  LightGroupExrInfo meta;
  meta.writtenByLsc = spec.get_string_attribute("lsc:format") == kFormatTag;
  meta.sceneHash = spec.get_string_attribute("lsc:sceneHash");

  // Groups: from the metadata, or every layer with R, G, B channels.
  std::vector<LightGroup> groups;
  std::vector<std::string> names = GetStringArray(spec, "lsc:groups");
  if (!names.empty()) {
    std::vector<std::string> lights = GetStringArray(spec, "lsc:groupLights");
    for (size_t g = 0; g < names.size(); ++g) {
      LightGroup lg;
      lg.name = names[g];
      if (g < lights.size()) lg.lights = SplitInts(lights[g]);
      groups.push_back(std::move(lg));
    }
  } else {
    std::vector<std::string> order;
    std::map<std::string, int> mask;  // layer -> bit set of R, G, B present
    for (const std::string &n : spec.channelnames) {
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
  bool withHalves = options.readHalves && spec.get_int_attribute("lsc:halves", 1) == 2;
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
    halfSpp = GetIntArray(spec, "lsc:halfSpp");
    if (halfSpp.size() != 2) halfSpp = DefaultHalfSamples(spec.get_int_attribute("lsc:spp", 0));
  } else {
    halfSpp = {int64_t(spec.get_int_attribute("lsc:spp", 0))};
  }
  std::vector<float> halfWeight(size_t(NH), 1.f);
  if (NH == 2 && halfSpp[0] > 0 && halfSpp[1] > 0 && halfSpp[0] != halfSpp[1])
    for (int h = 0; h < 2; ++h) halfWeight[size_t(h)] = float(halfSpp[size_t(h)]);

  LightGroupImage img(W, H, std::move(groups), NH);
  img.fullWidth = spec.full_width > 0 ? spec.full_width : W;
  img.fullHeight = spec.full_height > 0 ? spec.full_height : H;
  img.originX = spec.x - spec.full_x;
  img.originY = spec.y - spec.full_y;
  img.samplesPerPixel = spec.get_int_attribute("lsc:spp", 0);
  img.seed = std::strtoull(spec.get_string_attribute("lsc:seed").c_str(), nullptr, 10);
  for (int h = 0; h < NH; ++h) std::fill_n(img.Weight(h), img.NumPixels(), halfWeight[size_t(h)]);

  std::vector<int64_t> badCount(size_t(NH) * size_t(G), 0);
  std::vector<float> buf, scratch;
  const size_t C = size_t(spec.nchannels);
  const int rows = ChunkRows(size_t(W) * C * sizeof(float), H);
  for (int y0 = 0; y0 < H; y0 += rows) {
    const int y1 = std::min(H, y0 + rows);
    if (!ReadRows(in.get(), spec, y0, y1, &buf, &scratch)) {
      std::string e = in->geterror();
      return fail(e.empty() ? "cannot read pixels (truncated or corrupt file?)" : e);
    }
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
  std::vector<std::unique_ptr<OIIO::ImageInput>> in(N);
  std::vector<OIIO::ImageSpec> specs(N);
  for (size_t i = 0; i < N; ++i) {
    std::string why;
    if (!OpenExr(inputs[i], &in[i], &why)) return fail(inputs[i], why);
    specs[i] = in[i]->spec();
  }
  const OIIO::ImageSpec &s0 = specs[0];
  const std::vector<std::string> groups0 = GetStringArray(s0, "lsc:groups");
  std::string sceneHash;
  for (size_t i = 0; i < N; ++i) {
    const OIIO::ImageSpec &s = specs[i];
    if (s.width != s0.width || s.height != s0.height || s.x != s0.x || s.y != s0.y ||
        s.full_width != s0.full_width || s.full_height != s0.full_height || s.full_x != s0.full_x ||
        s.full_y != s0.full_y)
      return fail(inputs[i], "image windows differ from " + inputs[0]);
    if (s.channelnames != s0.channelnames) return fail(inputs[i], "channels differ from " + inputs[0]);
    if (GetStringArray(s, "lsc:groups") != groups0) return fail(inputs[i], "light groups differ from " + inputs[0]);
    if (s.get_int_attribute("lsc:halves", 1) != s0.get_int_attribute("lsc:halves", 1))
      return fail(inputs[i], "half-sample layers differ from " + inputs[0]);
    std::string h = s.get_string_attribute("lsc:sceneHash");
    if (!h.empty()) {
      if (!sceneHash.empty() && h != sceneHash)
        return fail(inputs[i], "scene hash \"" + h + "\" differs from \"" + sceneHash + "\": renders of different scenes");
      sceneHash = h;
    }
  }
  const bool halves = s0.get_int_attribute("lsc:halves", 1) == 2;

  // Per input: weight of full channels, of halfA and of halfB channels.
  bool allSpp = true;
  for (const OIIO::ImageSpec &s : specs) allSpp &= s.get_int_attribute("lsc:spp", 0) > 0;
  std::vector<double> wFull(N), wHalf[2] = {std::vector<double>(N), std::vector<double>(N)};
  int64_t sppSum = 0, halfSum[2] = {0, 0}, merged = 0;
  std::string seeds;
  for (size_t i = 0; i < N; ++i) {
    const OIIO::ImageSpec &s = specs[i];
    int64_t spp = s.get_int_attribute("lsc:spp", 0);
    std::vector<int64_t> hs = GetIntArray(s, "lsc:halfSpp");
    if (hs.size() != 2) hs = DefaultHalfSamples(spp);
    wFull[i] = allSpp ? double(spp) : 1.0;
    for (int h = 0; h < 2; ++h) wHalf[h][i] = allSpp && hs[size_t(h)] > 0 ? double(hs[size_t(h)]) : 1.0;
    sppSum += spp;
    halfSum[0] += hs[0];
    halfSum[1] += hs[1];
    merged += std::max(1, s.get_int_attribute("lsc:mergedRenders", 1));
    seeds += std::string(i ? "+" : "") + std::string(s.get_string_attribute("lsc:seed", "0"));
  }
  const size_t C = size_t(s0.nchannels);
  std::vector<int> cls(C, 0);  // 0 full, 1 halfA, 2 halfB
  if (halves)
    for (size_t c = 0; c < C; ++c) {
      const std::string &n = s0.channelnames[c];
      if (n.rfind(kHalfPrefix[0], 0) == 0) cls[c] = 1;
      else if (n.rfind(kHalfPrefix[1], 0) == 0) cls[c] = 2;
    }

  OIIO::ImageSpec spec(s0.width, s0.height, s0.nchannels, s0.format);
  spec.channelnames = s0.channelnames;
  spec.channelformats = s0.channelformats;
  spec.alpha_channel = -1;
  spec.x = s0.x;
  spec.y = s0.y;
  spec.full_x = s0.full_x;
  spec.full_y = s0.full_y;
  spec.full_width = s0.full_width;
  spec.full_height = s0.full_height;
  spec.attribute("compression", compression);
  spec.attribute("lsc:format", kFormatTag);
  spec.attribute("lsc:spp", int(std::clamp<int64_t>(sppSum, 0, INT32_MAX)));
  spec.attribute("lsc:seed", seeds);
  spec.attribute("lsc:halves", halves ? 2 : 1);
  spec.attribute("lsc:mergedRenders", int(merged));
  if (!sceneHash.empty()) spec.attribute("lsc:sceneHash", sceneHash);
  SetStringArray(&spec, "lsc:groups", groups0);
  SetStringArray(&spec, "lsc:groupLights", GetStringArray(s0, "lsc:groupLights"));
  if (halves) SetIntArray(&spec, "lsc:halfSpp", {halfSum[0], halfSum[1]});

  auto out = OIIO::ImageOutput::create("openexr");
  if (!out) return fail(output, OiioError("OpenImageIO has no OpenEXR writer"));
  AtomicFile af(output);
  if (!out->open(af.TempPath(), spec)) {
    std::string e = out->geterror();
    return fail(output, e.empty() ? "cannot create file" : e);
  }
  const int W = s0.width, H = s0.height;
  const int rows = ChunkRows(size_t(W) * C * (sizeof(double) + sizeof(float) * (N + 1)), H);
  std::vector<double> acc;
  std::vector<float> buf, scratch, outBuf(size_t(rows) * size_t(W) * C);
  double wTotal[3] = {0, 0, 0};
  for (size_t i = 0; i < N; ++i) {
    wTotal[0] += wFull[i];
    wTotal[1] += wHalf[0][i];
    wTotal[2] += wHalf[1][i];
  }
  bool ok = true;
  for (int y0 = 0; ok && y0 < H; y0 += rows) {
    const int y1 = std::min(H, y0 + rows);
    const size_t nv = size_t(y1 - y0) * size_t(W) * C;
    acc.assign(nv, 0.0);
    for (size_t i = 0; i < N; ++i) {
      if (!ReadRows(in[i].get(), specs[i], y0, y1, &buf, &scratch)) {
        std::string e = in[i]->geterror();
        return fail(inputs[i], e.empty() ? "cannot read pixels (truncated or corrupt file?)" : e);
      }
      const double w[3] = {wFull[i], wHalf[0][i], wHalf[1][i]};
      for (size_t k = 0; k < nv; ++k) acc[k] += double(buf[k]) * w[cls[k % C]];
    }
    for (size_t k = 0; k < nv; ++k) outBuf[k] = float(acc[k] / wTotal[cls[k % C]]);
    ok = out->write_scanlines(spec.y + y0, spec.y + y1, 0, OIIO::TypeDesc::FLOAT, outBuf.data());
  }
  std::string e = ok ? "" : out->geterror();
  if (!out->close() && ok) {
    ok = false;
    e = out->geterror();
  }
  if (!ok) return fail(output, e.empty() ? "write error" : e);
  return af.Commit(error);
}

}  // namespace lsc
