// lsc_oiio: the OpenImageIO module, loaded on demand by the core
// (image/oiio_module.h) for the image formats that the core does not read or
// write itself. Built as a MODULE library; its only export is lsc_oiio_api().
#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>
#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "image/oiio_module_abi.h"

namespace {
namespace OIIO = OIIO_NAMESPACE;

void SetError(char *err, size_t errSize, const std::string &message) {
  if (!err || errSize == 0) return;
  std::snprintf(err, errSize, "%s", message.c_str());
}

// OIIO keeps a per-thread error string; fetch (and clear) it so that it is
// neither lost nor attached to a later, unrelated error.
std::string OiioError(const std::string &fallback) {
  std::string e = OIIO::geterror();
  return e.empty() ? fallback : e;
}

void *OpenInput(const char *path, LscOiioImageInfo *info, char *err, size_t errSize) {
  try {
    // Keep straight (unassociated) alpha: pbrt-v3 uses the stored colour
    // values as they are, never premultiplied.
    OIIO::ImageSpec config;
    config.attribute("oiio:UnassociatedAlpha", 1);
    auto in = OIIO::ImageInput::open(path, &config);
    if (!in) {
      SetError(err, errSize, OiioError("cannot open image"));
      return nullptr;
    }
    const OIIO::ImageSpec &spec = in->spec();
    *info = LscOiioImageInfo{};
    info->width = spec.width;
    info->height = spec.height;
    info->x = spec.x;
    info->y = spec.y;
    info->fullX = spec.full_x;
    info->fullY = spec.full_y;
    info->fullWidth = spec.full_width;
    info->fullHeight = spec.full_height;
    info->fileChannels = spec.nchannels;
    info->depth = spec.depth;
    std::snprintf(info->format, sizeof(info->format), "%s", in->format_name());
    // Multi-layer files: keep the leading unlayered channels (OIIO lists R,
    // G, B, A first), at most four.
    int channels = 0;
    while (channels < std::min(spec.nchannels, 4) &&
           spec.channelnames[size_t(channels)].find('.') == std::string::npos)
      ++channels;
    if (channels == 0) channels = std::min(spec.nchannels, 4);
    info->channels = channels;
    info->alphaChannel = spec.alpha_channel < channels ? spec.alpha_channel : -1;
    return in.release();
  } catch (const std::exception &e) {
    SetError(err, errSize, e.what());
    return nullptr;
  }
}

int ReadPixels(void *handle, int channels, float *out, char *err, size_t errSize) {
  auto *in = static_cast<OIIO::ImageInput *>(handle);
  try {
    if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, out)) {
      std::string e = in->geterror();
      SetError(err, errSize, e.empty() ? "cannot read pixels (truncated or corrupt file?)" : e);
      return 0;
    }
    return 1;
  } catch (const std::exception &e) {
    SetError(err, errSize, e.what());
    return 0;
  }
}

void CloseInput(void *handle) {
  auto *in = static_cast<OIIO::ImageInput *>(handle);
  in->close();
  delete in;
}

int WriterFormat(const char *name, char *format, size_t formatSize, char *err, size_t errSize) {
  auto out = OIIO::ImageOutput::create(name);
  if (!out) {
    SetError(err, errSize, OiioError("no image writer for this file extension"));
    return 0;
  }
  std::snprintf(format, formatSize, "%s", out->format_name());
  return 1;
}

// Writes all of `bytes` to a new file at `path`; false with *why on any
// error (full disk, file-size limit, quota).
bool WriteWholeFile(const char *path, const std::vector<unsigned char> &bytes, std::string *why) {
  int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd < 0) {
    *why = std::string("cannot create file: ") + std::strerror(errno);
    return false;
  }
  size_t done = 0;
  while (done < bytes.size()) {
    ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      *why = "write error after " + std::to_string(done) + " of " + std::to_string(bytes.size()) + " bytes: " +
             std::strerror(n < 0 ? errno : ENOSPC);
      ::close(fd);
      return false;
    }
    done += size_t(n);
  }
  if (::close(fd) != 0) {
    *why = std::string("write error: ") + std::strerror(errno);
    return false;
  }
  return true;
}

// Reads back what OpenImageIO wrote to `filePath` with the plugin of `name`:
// the plugins that write to the file themselves do not all check their
// writes (targa's wrote only its header on a full disk and reported success).
bool VerifyWritten(const char *name, const char *filePath, int width, int height, int channels, std::string *why) {
  auto in = OIIO::ImageInput::create(name);
  OIIO::ImageSpec spec;
  if (!in || !in->open(filePath, spec)) {
    *why = "the written file does not read back: " + (in ? in->geterror() : OiioError("no reader"));
    return false;
  }
  std::vector<float> pixels(size_t(width) * size_t(height) * size_t(channels));
  bool ok = spec.width == width && spec.height == height && spec.nchannels >= channels &&
            in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, pixels.data());
  if (!ok) *why = "the written file does not read back (truncated?): " + in->geterror();
  in->close();
  return ok;
}

int WriteImage(const char *name, const char *filePath, int width, int height, int channels, int isFloat,
               const void *data, char *err, size_t errSize) {
  try {
    auto out = OIIO::ImageOutput::create(name);
    if (!out) {
      SetError(err, errSize, OiioError("no image writer for this file extension"));
      return 0;
    }
    const OIIO::TypeDesc type = isFloat ? OIIO::TypeDesc::FLOAT : OIIO::TypeDesc::UINT8;
    OIIO::ImageSpec spec(width, height, channels, type);
    if (channels == 1) spec.channelnames = {"Y"};
    if (channels == 2) spec.channelnames = {"Y", "A"};
    spec.alpha_channel = channels == 4 ? 3 : (channels == 2 ? 1 : -1);
    // Our pixels carry straight alpha: stop OIIO from un-premultiplying.
    spec.attribute("oiio:UnassociatedAlpha", 1);
    // Where the plugin can, it encodes into memory and the bytes are written
    // here with every error checked (libjpeg would exit() on a write error,
    // leaving the temporary and naming no file); the rest write the file
    // themselves and are read back.
    const bool proxy = out->supports("ioproxy");
    std::vector<unsigned char> bytes;
    OIIO::Filesystem::IOVecOutput memory(bytes);
    OIIO::Filesystem::IOProxy *memoryProxy = &memory;  // the attribute holds the pointer's value
    if (proxy) spec.attribute("oiio:ioproxy", OIIO::TypeDesc::PTR, &memoryProxy);
    if (!out->open(filePath, spec)) {
      std::string e = out->geterror();
      SetError(err, errSize, e.empty() ? "cannot create file" : e);
      return 0;
    }
    bool ok = out->write_image(type, data);
    std::string e = ok ? "" : out->geterror();
    if (!out->close() && ok) {
      ok = false;
      e = out->geterror();
    }
    if (ok && proxy) ok = WriteWholeFile(filePath, bytes, &e);
    if (ok && !proxy) ok = VerifyWritten(name, filePath, width, height, channels, &e);
    if (!ok) SetError(err, errSize, e.empty() ? "write error" : e);
    return ok ? 1 : 0;
  } catch (const std::exception &e) {
    SetError(err, errSize, e.what());
    return 0;
  }
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const LscOiioApi *lsc_oiio_api(void) {
  static const LscOiioApi api = {LSC_OIIO_ABI_VERSION, OIIO_VERSION_STRING, OpenInput, ReadPixels,
                                 CloseInput,           WriterFormat,        WriteImage};
  return &api;
}
