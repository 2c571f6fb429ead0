#include "image/exr_file.h"
#include "util/input_files.h"

#include <ImfChannelList.h>
#include <ImfIntAttribute.h>
#include <ImfStandardAttributes.h>
#include <ImfStringAttribute.h>
#include <ImfStringVectorAttribute.h>
#include <ImfThreading.h>
#include <ImfVecAttribute.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <mutex>
#include <thread>

namespace lsc {

bool HasExrMagic(const std::string &path) {
  FILE *f = std::fopen(path.c_str(), "rb");
  if (!f) return false;
  unsigned char m[4] = {0, 0, 0, 0};
  size_t n = std::fread(m, 1, 4, f);
  std::fclose(f);
  // 20000630, little endian
  return n == 4 && m[0] == 0x76 && m[1] == 0x2f && m[2] == 0x31 && m[3] == 0x01;
}

bool SetExrCompression(Imf::Header *header, const std::string &spec, std::string *why) {
  std::string name = spec, level;
  if (size_t colon = spec.find(':'); colon != std::string::npos) {
    name = spec.substr(0, colon);
    level = spec.substr(colon + 1);
  }
  static const struct {
    const char *name;
    Imf::Compression c;
  } kNames[] = {{"none", Imf::NO_COMPRESSION},      {"rle", Imf::RLE_COMPRESSION},   {"zips", Imf::ZIPS_COMPRESSION},
                {"zip", Imf::ZIP_COMPRESSION},       {"piz", Imf::PIZ_COMPRESSION},   {"pxr24", Imf::PXR24_COMPRESSION},
                {"b44", Imf::B44_COMPRESSION},       {"b44a", Imf::B44A_COMPRESSION}, {"dwaa", Imf::DWAA_COMPRESSION},
                {"dwab", Imf::DWAB_COMPRESSION}};
  for (const auto &k : kNames) {
    if (name != k.name) continue;
    header->compression() = k.c;
    if (!level.empty()) {
      char *end = nullptr;
      double v = std::strtod(level.c_str(), &end);
      if (end == level.c_str() || *end) {
        if (why) *why = "bad EXR compression level \"" + level + "\" in \"" + spec + "\"";
        return false;
      }
      if (k.c == Imf::ZIP_COMPRESSION || k.c == Imf::ZIPS_COMPRESSION)
        header->zipCompressionLevel() = std::clamp(int(v), 1, 9);
      else if (k.c == Imf::DWAA_COMPRESSION || k.c == Imf::DWAB_COMPRESSION)
        header->dwaCompressionLevel() = float(v);
    }
    return true;
  }
  if (why)
    *why = "unknown EXR compression \"" + spec + "\" (expected none, rle, zips, zip, piz, pxr24, b44, b44a, dwaa or dwab)";
  return false;
}

void InitExrThreads() {
  static std::once_flag once;
  std::call_once(once, [] { Imf::setGlobalThreadCount(int(std::max(1u, std::thread::hardware_concurrency()))); });
}

bool OpenExrInput(const std::string &path, std::unique_ptr<Imf::InputFile> *in, std::string *why) {
  if (!CheckInputFile(path, why)) return false;
  FILE *f = std::fopen(path.c_str(), "rb");
  if (!f) {
    *why = std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  std::fclose(f);
  if (!HasExrMagic(path)) {
    *why = "not an OpenEXR file (no EXR magic number)";
    return false;
  }
  InitExrThreads();
  try {
    auto file = std::make_unique<Imf::InputFile>(path.c_str());
    const Imf::Header &h = file->header();
    if (h.hasType() && (h.type() == "deepscanline" || h.type() == "deeptile")) {
      *why = "deep EXR files are not supported";
      return false;
    }
    const Imath::Box2i &dw = h.dataWindow();
    if (dw.max.x < dw.min.x || dw.max.y < dw.min.y || h.channels().begin() == h.channels().end()) {
      *why = "EXR has no pixels";
      return false;
    }
    *in = std::move(file);
    return true;
  } catch (const std::exception &e) {
    *why = std::string("cannot read EXR: ") + e.what();
    return false;
  }
}

bool ExrFileIsComplete(const std::string &path, std::string *why) {
  try {
    Imf::InputFile in(path.c_str());
    if (in.isComplete()) return true;
    *why = "EXR written incompletely (disk full?)";
  } catch (const std::exception &e) {
    *why = std::string("EXR written incompletely: ") + e.what();
  }
  return false;
}

std::vector<std::string> ExrChannelNames(const Imf::Header &header) {
  std::vector<std::string> names;
  for (auto it = header.channels().begin(); it != header.channels().end(); ++it) names.emplace_back(it.name());
  return names;
}

Imf::Slice InterleavedFloatSlice(float *rows, const Imath::Box2i &dw, int y0, int channels, int c) {
  const size_t xStride = sizeof(float) * size_t(channels);
  const int64_t w = int64_t(dw.max.x) - dw.min.x + 1;
  return Imf::Slice::Make(Imf::FLOAT, rows + c, Imath::V2i(dw.min.x, y0), w, 1, xStride, xStride * size_t(w));
}

std::string ExrString(const Imf::Header &header, const char *name, const std::string &def) {
  if (auto *a = header.findTypedAttribute<Imf::StringAttribute>(name)) return a->value();
  return def;
}

int ExrInt(const Imf::Header &header, const char *name, int def) {
  if (auto *a = header.findTypedAttribute<Imf::IntAttribute>(name)) return a->value();
  return def;
}

std::vector<std::string> ExrStrings(const Imf::Header &header, const char *name) {
  if (auto *a = header.findTypedAttribute<Imf::StringVectorAttribute>(name)) return a->value();
  if (auto *a = header.findTypedAttribute<Imf::StringAttribute>(name)) return {a->value()};
  return {};
}

std::vector<int64_t> ExrInts(const Imf::Header &header, const char *name) {
  if (auto *a = header.findTypedAttribute<Imf::V2iAttribute>(name)) return {a->value().x, a->value().y};
  if (auto *a = header.findTypedAttribute<Imf::V3iAttribute>(name))
    return {a->value().x, a->value().y, a->value().z};
  if (auto *a = header.findTypedAttribute<Imf::IntAttribute>(name)) return {a->value()};
  return {};
}

void SetExrString(Imf::Header *header, const char *name, const std::string &value) {
  header->insert(name, Imf::StringAttribute(value));
}

void SetExrInt(Imf::Header *header, const char *name, int value) { header->insert(name, Imf::IntAttribute(value)); }

void SetExrStrings(Imf::Header *header, const char *name, const std::vector<std::string> &values) {
  if (values.empty()) return;
  header->insert(name, Imf::StringVectorAttribute(values));
}

bool SetExrInts(Imf::Header *header, const char *name, const std::vector<int64_t> &values) {
  auto c = [](int64_t v) { return int(std::clamp<int64_t>(v, INT32_MIN, INT32_MAX)); };
  if (values.size() == 1) header->insert(name, Imf::IntAttribute(c(values[0])));
  else if (values.size() == 2) header->insert(name, Imf::V2iAttribute(Imath::V2i(c(values[0]), c(values[1]))));
  else if (values.size() == 3)
    header->insert(name, Imf::V3iAttribute(Imath::V3i(c(values[0]), c(values[1]), c(values[2]))));
  else return false;
  return true;
}

void SetExrCapDate(Imf::Header *header) {
  std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof(buf), "%Y:%m:%d %H:%M:%S", &tm);
  Imf::addCapDate(*header, buf);
}

}  // namespace lsc
