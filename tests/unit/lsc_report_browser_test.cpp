// Opens the LSC's HTML report in headless Chromium and checks that its
// embedded images really render (skipped when Debian's chromium is absent).
#include <doctest/doctest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "image/image_io.h"
#include "lsc/light_source_cleaner.h"
#include "lsc/report.h"

using namespace lsc;
namespace fs = std::filesystem;

namespace {
std::string FindChromium() {
  for (const char *p : {"/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome"})
    if (fs::exists(p)) return p;
  return "";
}
// Pixels of the screenshot within `tol` of an 8-bit colour.
int CountColour(const Image &img, float r, float g, float b, float tol) {
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      float pr = LinearToSrgb(img.At(x, y, 0)) * 255, pg = LinearToSrgb(img.At(x, y, 1)) * 255,
            pb = LinearToSrgb(img.At(x, y, 2)) * 255;
      n += std::fabs(pr - r) < tol && std::fabs(pg - g) < tol && std::fabs(pb - b) < tol;
    }
  return n;
}
}  // namespace

TEST_CASE("lsc report: the HTML page renders its images in headless Chromium") {
  std::string chromium = FindChromium();
  if (chromium.empty()) {
    MESSAGE("chromium not installed (apt-get install chromium): skipping the browser test of the LSC report");
    return;
  }
  LscResult r;
  r.optimizer = "sparse";
  r.width = 96;
  r.height = 64;
  r.lightsBefore = 3;
  r.lightsAfter = 2;
  r.originalImage.assign(size_t(r.width) * r.height * 3, 0.f);
  for (size_t p = 0; p < r.originalImage.size(); p += 3) { r.originalImage[p] = 1.f; r.originalImage[p + 1] = 0.2f; }
  r.reducedImage = r.originalImage;
  for (size_t p = 0; p < r.reducedImage.size() / 2; p += 3) r.reducedImage[p + 1] = 0.f;  // top half differs
  r.trace = {{0, 1.0, 3, 1.0}, {1, 0.5, 2, 0.5}};
  fs::path dir = fs::temp_directory_path() / ("lsc_browser_" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::string err;
  REQUIRE(WriteLscReport(r, (dir / "r.json").string(), (dir / "r.html").string(), &err));
  fs::path shot = dir / "shot.png";
  std::string cmd = "timeout 120 " + chromium +
                    " --headless --no-sandbox --disable-gpu --hide-scrollbars --window-size=1400,900 --screenshot=" +
                    shot.string() + " file://" + (dir / "r.html").string() + " > " + (dir / "log.txt").string() + " 2>&1";
  int rc = std::system(cmd.c_str());
  REQUIRE_MESSAGE(rc == 0, "chromium failed: see " << (dir / "log.txt").string());
  Image img;
  REQUIRE(ReadImage(shot.string(), &img, &err, true));
  // The original image is display (255, 124, 0); the heat map's bottom half
  // is black and its top half shows the error colour.
  int orange = CountColour(img, 255, 124, 0, 6);
  MESSAGE("screenshot " << img.width << "x" << img.height << ": " << orange << " orange pixels");
  CHECK(orange >= r.width * r.height);  // the original and half of the reduced image
  fs::remove_all(dir);
}
