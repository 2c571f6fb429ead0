#include "image/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>

#include "image/pfm.h"
#include "util/atomic_file.h"

namespace lsc {
namespace OIIO = OIIO_NAMESPACE;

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

// OIIO keeps a per-thread error string; fetch (and clear) it so that it is
// neither lost nor attached to a later, unrelated error.
std::string OiioError(const std::string &fallback) {
  std::string e = OIIO::geterror();
  return e.empty() ? fallback : e;
}

constexpr size_t kMaxImageValues = size_t(1) << 31;  // 8 GiB of floats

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
  if (LowerExtension(path) == "pfm") {
    if (!ReadPfm(path, &img, error)) return false;
  } else {
    // Keep straight (unassociated) alpha: pbrt-v3 uses the stored colour
    // values as they are, never premultiplied.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) return fail(OiioError("cannot open image"));
    const OIIO::ImageSpec &spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
      return fail("image has no pixels (" + std::to_string(spec.width) + "x" + std::to_string(spec.height) + ")");
    if (spec.depth > 1) return fail("volume images are not supported");
    // Multi-layer files (e.g. light-group EXRs): keep the leading unlayered
    // channels (OIIO lists R, G, B, A first), at most four.
    int channels = 0;
    while (channels < std::min(spec.nchannels, 4) &&
           spec.channelnames[size_t(channels)].find('.') == std::string::npos)
      ++channels;
    if (channels == 0) channels = std::min(spec.nchannels, 4);
    size_t values = size_t(spec.width) * size_t(spec.height) * size_t(channels);
    if (values > kMaxImageValues)
      return fail("image too large (" + std::to_string(spec.width) + "x" + std::to_string(spec.height) + ")");
    img = Image(spec.width, spec.height, channels);
    if (spec.full_width > 0 && spec.full_height > 0 &&
        (spec.full_width != spec.width || spec.full_height != spec.height || spec.x != spec.full_x ||
         spec.y != spec.full_y)) {
      img.fullWidth = spec.full_width;
      img.fullHeight = spec.full_height;
      img.originX = spec.x - spec.full_x;
      img.originY = spec.y - spec.full_y;
    }
    alphaChannel = spec.alpha_channel < channels ? spec.alpha_channel : -1;
    if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, img.pixels.data())) {
      std::string e = in->geterror();
      return fail(e.empty() ? "cannot read pixels (truncated or corrupt file?)" : e);
    }
    in->close();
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

bool WriteImage(const std::string &path, const Image &image, std::string *error) {
  auto fail = [&](const std::string &why) {
    if (error) *error = path + ": " + why;
    return false;
  };
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != size_t(image.width) * size_t(image.height) * size_t(image.channels))
    return fail("cannot write an empty or inconsistent image");
  if (LowerExtension(path) == "pfm") return WritePfm(path, image, error);

  // The plugin is chosen from the real name; the data goes to the temporary.
  auto out = OIIO::ImageOutput::create(path);
  if (!out) return fail(OiioError("no image writer for this file extension"));
  std::string format = out->format_name();
  bool floatFormat = format == "openexr" || format == "hdr" || format == "tiff" || format == "fits";

  OIIO::ImageSpec spec(image.width, image.height, image.channels,
                       floatFormat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8);
  int alpha = image.channels == 4 ? 3 : (image.channels == 2 ? 1 : -1);
  if (image.channels == 1) spec.channelnames = {"Y"};
  if (image.channels == 2) spec.channelnames = {"Y", "A"};
  spec.alpha_channel = alpha;
  // Our pixels carry straight alpha: stop OIIO from un-premultiplying.
  spec.attribute("oiio:UnassociatedAlpha", 1);
  if (format == "openexr" && image.fullWidth > 0 && image.fullHeight > 0) {
    spec.x = image.originX;
    spec.y = image.originY;
    spec.full_x = 0;
    spec.full_y = 0;
    spec.full_width = image.fullWidth;
    spec.full_height = image.fullHeight;
  }
  if (format == "openexr") spec.attribute("compression", "zip");

  std::vector<uint8_t> bytes;
  const void *data = image.pixels.data();
  OIIO::TypeDesc dataType = OIIO::TypeDesc::FLOAT;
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
    data = bytes.data();
    dataType = OIIO::TypeDesc::UINT8;
  }

  AtomicFile af(path);
  if (!out->open(af.TempPath(), spec)) {
    std::string e = out->geterror();
    return fail(e.empty() ? "cannot create file" : e);
  }
  bool ok = out->write_image(dataType, data);
  std::string e = ok ? "" : out->geterror();
  if (!out->close() && ok) {
    ok = false;
    e = out->geterror();
  }
  if (!ok) return fail(e.empty() ? "write error" : e);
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
