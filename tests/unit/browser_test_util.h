// The browser tests' helpers (tests/browser drives Debian's headless
// Chromium with playwright-core): skip reasons, the driver's outputs (canvas
// pixels, the page's float images, its result.json) and their comparison
// with the C++ side.
#pragma once
#include <doctest/doctest.h>

#include <Imath/half.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "file_test_util.h"
#include "film/light_group_image.h"
#include "lsc/json_value.h"
#include "process_test_util.h"

namespace lsc::test {

inline std::string BrowserSkipReason() {
  bool chromium = false;
  for (const char *p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    chromium = chromium || std::filesystem::exists(p);
  if (!chromium) return "chromium not installed (LSC_WITH_CHROMIUM=1 scripts/install-deps.sh)";
  if (RunShell("node --version").exitCode != 0) return "node not installed";
  if (!std::filesystem::exists(std::filesystem::path(LSC_SOURCE_DIR) / "tests/browser/node_modules/playwright-core"))
    return "tests/browser/node_modules missing (scripts/install-deps.sh runs npm ci there)";
  return "";
}

inline std::vector<float> ReadFloats(const std::filesystem::path &p) {
  std::string b = ReadFileBytes(p);
  std::vector<float> v(b.size() / 4);
  std::memcpy(v.data(), b.data(), v.size() * 4);
  return v;
}

// Standard base64 (the pages' data: URIs), '=' padding; stops at anything else.
inline std::string Base64Decode(const std::string &in) {
  auto val = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    return c == '+' ? 62 : c == '/' ? 63 : -1;
  };
  std::string out;
  unsigned bits = 0;
  int n = 0;
  for (char c : in) {
    const int v = val(c);
    if (v < 0) break;
    bits = (bits << 6) | unsigned(v);
    n += 6;
    if (n >= 8) {
      n -= 8;
      out += char((bits >> n) & 0xff);
    }
  }
  return out;
}

inline JsonValue ReadJson(const std::filesystem::path &p) { return ParseJson(ReadFileBytes(p), p.string()); }

// Largest |canvas - expected| over the pixels of one half of the canvas
// (0: the image, 1: the heat map) and how many differ by more than `tol`.
struct CanvasDiff {
  int maxDiff = 0;
  size_t over = 0;
  size_t worst = 0;  // index (3 * pixel + channel) of the largest difference
};
inline CanvasDiff CompareHalf(const std::string &rgba, int W, int H, int which,
                              const std::vector<unsigned char> &expected, int tol) {
  CanvasDiff d;
  REQUIRE(rgba.size() == size_t(8) * W * H);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      for (int c = 0; c < 3; ++c) {
        int got = (unsigned char)rgba[(size_t(y) * 2 * W + size_t(which * W + x)) * 4 + size_t(c)];
        int want = expected[(size_t(y) * W + size_t(x)) * 3 + size_t(c)];
        int e = std::abs(got - want);
        if (e > d.maxDiff) {
          d.maxDiff = e;
          d.worst = (size_t(y) * W + size_t(x)) * 3 + size_t(c);
        }
        d.over += e > tol;
      }
  return d;
}

// The buffers' groups as the page holds them (half floats).
inline LightGroupImage HalfQuantized(const LightGroupImage &b) {
  LightGroupImage q(b.Width(), b.Height(), b.Groups(), 1);
  for (int g = 0; g < b.NumGroups(); ++g) {
    std::vector<float> rgb = b.GroupRGB(g, -1);
    for (float &v : rgb) v = float(Imath::half(v));
    q.SetNormalized(0, g, rgb);
  }
  q.SetUnitWeights(0);
  return q;
}

inline size_t GroupIndex(const LightGroupImage &b, const std::string &name) {
  for (size_t g = 0; g < b.Groups().size(); ++g)
    if (b.Groups()[g].name == name) return g;
  FAIL("no group " << name);
  return 0;
}

}  // namespace lsc::test
