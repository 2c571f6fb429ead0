#include "image/image_io.h"

#include <ImfChannelList.h>
#include <ImfOutputFile.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <cmath>
#include <cstdint>
#include <fstream>

#include "image/exr_file.h"
#include "image/oiio_module.h"
#include "image/pfm.h"
#include "image/png_io.h"
#include "util/atomic_file.h"
#include "util/memory_limit.h"
#include "util/input_files.h"

namespace lsc {

float LinearToSrgb(float v) {
  if (v <= 0.0031308f) return 12.92f * v;
  return 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
}

float SrgbToLinear(float v) {
  if (v <= 0.04045f) return v * (1.f / 12.92f);
  return std::pow((v + 0.055f) * (1.f / 1.055f), 2.4f);
}

namespace {

std::string LowerExtension(const std::string &path) {
  size_t slash = path.find_last_of('/');
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot + 1);
  for (char &c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

constexpr size_t kMaxImageValues = size_t(1) << 31;  // 8 GiB of floats

// The channels ReadImage keeps from an EXR: the unlayered ones (no '.'),
// R, G, B, A first (as OpenImageIO lists them), at most four; a file with
// only layered channels gives its first four.
std::vector<std::string> ExrImageChannels(const std::vector<std::string> &names, int *alpha) {
  std::vector<std::string> top, picked;
  for (const std::string &n : names)
    if (n.find('.') == std::string::npos) top.push_back(n);
  if (top.empty()) top = names;
  for (const char *special : {"R", "G", "B", "A"})
    if (std::find(top.begin(), top.end(), special) != top.end()) picked.push_back(special);
  for (const std::string &n : top)
    if (std::find(picked.begin(), picked.end(), n) == picked.end()) picked.push_back(n);
  if (picked.size() > 4) picked.resize(4);
  *alpha = -1;
  for (size_t c = 0; c < picked.size(); ++c)
    if (picked[c] == "A") *alpha = int(c);
  return picked;
}

bool ReadExrImage(const std::string &path, Image *out, int *alpha, std::string *why) {
  std::unique_ptr<Imf::InputFile> in;
  if (!OpenExrInput(path, &in, why)) return false;
  try {
    const Imf::Header &h = in->header();
    const Imath::Box2i dw = h.dataWindow(), disp = h.displayWindow();
    const int64_t w = int64_t(dw.max.x) - dw.min.x + 1, hgt = int64_t(dw.max.y) - dw.min.y + 1;
    std::vector<std::string> channels = ExrImageChannels(ExrChannelNames(h), alpha);
    if (size_t(w) * size_t(hgt) * channels.size() > kMaxImageValues) {
      *why = "image too large (" + std::to_string(w) + "x" + std::to_string(hgt) + ")";
      return false;
    }
    std::string mem;
    if (!CheckFitsInMemory(size_t(w) * size_t(hgt) * channels.size() * sizeof(float), "decoding it", &mem)) {
      *why = "image too large (" + std::to_string(w) + "x" + std::to_string(hgt) + "): " + mem;
      return false;
    }
    Image img(int(w), int(hgt), int(channels.size()));
    Imf::FrameBuffer fb;
    for (size_t c = 0; c < channels.size(); ++c) {
      const size_t xs = sizeof(float) * channels.size();
      fb.insert(channels[c], Imf::Slice::Make(Imf::FLOAT, img.pixels.data() + c, dw, xs, xs * size_t(w)));
    }
    in->setFrameBuffer(fb);
    in->readPixels(dw.min.y, dw.max.y);
    const int fullW = disp.max.x - disp.min.x + 1, fullH = disp.max.y - disp.min.y + 1;
    if (fullW != img.width || fullH != img.height || dw.min.x != disp.min.x || dw.min.y != disp.min.y) {
      img.fullWidth = fullW;
      img.fullHeight = fullH;
      img.originX = dw.min.x - disp.min.x;
      img.originY = dw.min.y - disp.min.y;
    }
    *out = std::move(img);
    return true;
  } catch (const std::exception &e) {
    *why = std::string("cannot read pixels (truncated or corrupt file?): ") + e.what();
    return false;
  }
}

bool WriteExrImage(const std::string &tempPath, const Image &image, std::string *why) {
  InitExrThreads();
  try {
    const bool window = image.fullWidth > 0 && image.fullHeight > 0;
    Imath::Box2i disp(Imath::V2i(0, 0), window ? Imath::V2i(image.fullWidth - 1, image.fullHeight - 1)
                                               : Imath::V2i(image.width - 1, image.height - 1));
    Imath::V2i origin = window ? Imath::V2i(image.originX, image.originY) : Imath::V2i(0, 0);
    Imath::Box2i dw(origin, origin + Imath::V2i(image.width - 1, image.height - 1));
    Imf::Header header(disp, dw);
    if (!SetExrCompression(&header, "zip", why)) return false;
    static const char *const kNames[4][4] = {{"Y"}, {"Y", "A"}, {"R", "G", "B"}, {"R", "G", "B", "A"}};
    std::vector<std::string> names;
    for (int c = 0; c < image.channels; ++c)
      names.push_back(image.channels <= 4 ? kNames[image.channels - 1][c] : "channel" + std::to_string(c));
    for (const std::string &n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
    SetExrCapDate(&header);
    {
      Imf::OutputFile file(tempPath.c_str(), header);
      Imf::FrameBuffer fb;
      const size_t xs = sizeof(float) * size_t(image.channels);
      for (int c = 0; c < image.channels; ++c)
        fb.insert(names[size_t(c)], Imf::Slice::Make(Imf::FLOAT, image.pixels.data() + c, dw, xs, xs * size_t(image.width)));
      file.setFrameBuffer(fb);
      file.writePixels(image.height);
    }  // the destructor writes the offset table
    return ExrFileIsComplete(tempPath, why);
  } catch (const std::exception &e) {
    *why = e.what();
    return false;
  }
}

bool WriteBytes(const std::string &path, const std::vector<unsigned char> &bytes, std::string *why) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) {
    *why = "cannot create file";
    return false;
  }
  f.write(reinterpret_cast<const char *>(bytes.data()), std::streamsize(bytes.size()));
  f.close();
  if (!f) {
    *why = "write error";
    return false;
  }
  return true;
}

// Formats OpenImageIO (the module) stores as float; the rest get 8 bits.
bool IsFloatFormat(const std::string &format) {
  return format == "openexr" || format == "hdr" || format == "tiff" || format == "fits";
}

std::string ModuleError(const std::string &path, const char *what, const std::string &why) {
  std::string ext = LowerExtension(path);
  return path + ": " + what + " " + (ext.empty() ? std::string("this") : "." + ext) +
         " images needs OpenImageIO, but " + why;
}

bool ReadWithModule(const std::string &path, Image *out, int *alpha, std::string *error) {
  std::string why;
  const LscOiioApi *api = OiioModule(&why);
  if (!api) {
    if (error) *error = ModuleError(path, "reading", why);
    return false;
  }
  char err[1024] = "";
  LscOiioImageInfo info{};
  void *handle = api->openInput(path.c_str(), &info, err, sizeof(err));
  auto fail = [&](const std::string &m) {
    if (handle) api->closeInput(handle);
    if (error) *error = path + ": " + m;
    return false;
  };
  if (!handle) return fail(err[0] ? err : "cannot open image");
  if (info.width <= 0 || info.height <= 0 || info.fileChannels <= 0)
    return fail("image has no pixels (" + std::to_string(info.width) + "x" + std::to_string(info.height) + ")");
  if (info.depth > 1) return fail("volume images are not supported");
  size_t values = size_t(info.width) * size_t(info.height) * size_t(info.channels);
  if (values > kMaxImageValues)
    return fail("image too large (" + std::to_string(info.width) + "x" + std::to_string(info.height) + ")");
  if (std::string mem; !CheckFitsInMemory(values * sizeof(float), "decoding it", &mem))
    return fail("image too large (" + std::to_string(info.width) + "x" + std::to_string(info.height) + "): " + mem);
  Image img(info.width, info.height, info.channels);
  if (info.fullWidth > 0 && info.fullHeight > 0 &&
      (info.fullWidth != info.width || info.fullHeight != info.height || info.x != info.fullX ||
       info.y != info.fullY)) {
    img.fullWidth = info.fullWidth;
    img.fullHeight = info.fullHeight;
    img.originX = info.x - info.fullX;
    img.originY = info.y - info.fullY;
  }
  if (!api->readPixels(handle, info.channels, img.pixels.data(), err, sizeof(err)))
    return fail(err[0] ? err : "cannot read pixels (truncated or corrupt file?)");
  api->closeInput(handle);
  *alpha = info.alphaChannel;
  *out = std::move(img);
  return true;
}

}  // namespace

bool DefaultTextureGamma(const std::string &path) {
  std::string ext = LowerExtension(path);
  return ext == "png" || ext == "tga" || ext == "jpg" || ext == "jpeg" || ext == "bmp" || ext == "gif";
}

bool ReadImage(const std::string &path, Image *out, std::string *error, bool srgbToLinear) {
  auto fail = [&](const std::string &why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  Image img;
  int alphaChannel = -1;
  std::string why;
  if (!CheckInputFile(path, &why)) return fail(why);
  const std::string ext = LowerExtension(path);
  // EXR and PNG are recognised by content, PFM by extension (as pbrt-v3);
  // everything else goes to OpenImageIO, loaded now if not yet.
  if (ext == "pfm") {
    if (!ReadPfm(path, &img, error)) return false;
  } else if (HasExrMagic(path)) {
    if (!ReadExrImage(path, &img, &alphaChannel, &why)) return fail(why);
  } else if (HasPngMagic(path)) {
    if (!ReadPng(path, &img, &alphaChannel, &why)) return fail(why);
  } else if (ext == "exr" || ext == "png" || !std::ifstream(path)) {
    // Not worth loading OpenImageIO to be told the same.
    if (!std::ifstream(path)) return fail(std::string("cannot open: ") + std::strerror(errno));
    return fail(std::string("not a") + (ext == "exr" ? "n OpenEXR" : " PNG") + " file (wrong magic number)");
  } else {
    if (!ReadWithModule(path, &img, &alphaChannel, error)) return false;
  }
  if (srgbToLinear) {
    for (size_t i = 0; i < img.pixels.size(); ++i) {
      int c = int(i % size_t(img.channels));
      if (c != alphaChannel) img.pixels[i] = SrgbToLinear(img.pixels[i]);
    }
  }
  *out = std::move(img);
  return true;
}

bool ReadImageSize(const std::string &path, int *width, int *height, int *channels, std::string *error) {
  auto fail = [&](const std::string &why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  std::string why;
  if (!CheckInputFile(path, &why)) return fail(why);
  if (LowerExtension(path) == "pfm") return fail("no header-only size for PFM (its pixels are all in the file)");
  if (HasExrMagic(path)) {
    std::unique_ptr<Imf::InputFile> in;
    if (!OpenExrInput(path, &in, &why)) return fail(why);
    const Imath::Box2i dw = in->header().dataWindow();
    int alpha;
    *width = dw.max.x - dw.min.x + 1;
    *height = dw.max.y - dw.min.y + 1;
    *channels = int(ExrImageChannels(ExrChannelNames(in->header()), &alpha).size());
    return true;
  }
  if (HasPngMagic(path)) return ReadPngSize(path, width, height, channels, &why) || fail(why);
  const LscOiioApi *api = OiioModule(&why);
  if (!api) return fail(why);
  char err[1024] = "";
  LscOiioImageInfo info{};
  void *handle = api->openInput(path.c_str(), &info, err, sizeof(err));
  if (!handle) return fail(err[0] ? err : "cannot open image");
  api->closeInput(handle);
  *width = info.width;
  *height = info.height;
  *channels = info.channels;
  return true;
}

bool WriteImage(const std::string &path, const Image &image, std::string *error) {
  auto fail = [&](const std::string &why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != size_t(image.width) * size_t(image.height) * size_t(image.channels))
    return fail("cannot write an empty or inconsistent image");
  const std::string ext = LowerExtension(path);
  if (ext == "pfm") return WritePfm(path, image, error);

  // The format is chosen from the real name; the data goes to the temporary.
  const bool exr = ext == "exr", png = ext == "png";
  const LscOiioApi *api = nullptr;
  std::string format = exr ? "openexr" : "png", why;
  char err[1024] = "";
  if (!exr && !png) {
    api = OiioModule(&why);
    if (!api) {
      if (error) *error = ModuleError(path, "writing", why);
      return false;
    }
    char name[64] = "";
    if (!api->writerFormat(path.c_str(), name, sizeof(name), err, sizeof(err)))
      return fail(err[0] ? err : "no image writer for this file extension");
    format = name;
  }
  if (exr) {
    AtomicFile af(path);
    if (!WriteExrImage(af.TempPath(), image, &why)) return fail(why);
    return af.Commit(error);
  }

  const bool floatFormat = IsFloatFormat(format);
  int alpha = image.channels == 4 ? 3 : (image.channels == 2 ? 1 : -1);
  std::vector<uint8_t> bytes;
  if (!floatFormat) {
    // pbrt-v3's WriteImage: sRGB curve, then clamp(255 v + 0.5) and truncate.
    bytes.resize(image.pixels.size());
    for (size_t i = 0; i < bytes.size(); ++i) {
      int c = int(i % size_t(image.channels));
      float v = image.pixels[i];
      float e = c == alpha ? v : LinearToSrgb(v);
      if (std::isnan(e)) e = 0.f;
      bytes[i] = uint8_t(std::clamp(255.f * e + 0.5f, 0.f, 255.f));
    }
  }

  AtomicFile af(path);
  if (png) {
    if (image.channels > 4) return fail("PNG holds at most 4 channels, the image has " + std::to_string(image.channels));
    std::vector<unsigned char> encoded = EncodePngBytes(image.width, image.height, image.channels, bytes.data(), &why);
    if (encoded.empty() || !WriteBytes(af.TempPath(), encoded, &why)) return fail(why);
  } else {
    const void *data = floatFormat ? static_cast<const void *>(image.pixels.data()) : bytes.data();
    if (!api->writeImage(path.c_str(), af.TempPath().c_str(), image.width, image.height, image.channels,
                         floatFormat ? 1 : 0, data, err, sizeof(err)))
      return fail(err[0] ? err : "write error");
  }
  return af.Commit(error);
}

Image ToRGB(const Image &image) {
  if (image.channels == 3) return image;
  Image rgb(image.width, image.height, 3);
  rgb.fullWidth = image.fullWidth;
  rgb.fullHeight = image.fullHeight;
  rgb.originX = image.originX;
  rgb.originY = image.originY;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x)
      for (int c = 0; c < 3; ++c)
        rgb.At(x, y, c) = image.channels >= 3 ? image.At(x, y, c) : image.At(x, y, 0);
  return rgb;
}

}  // namespace lsc
