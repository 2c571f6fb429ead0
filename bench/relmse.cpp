// Prints relMSE / RMSE / means of a test image against a reference, with the
// formula of refs/README.md: relMSE = mean (x-r)^2 / (r^2 + 1e-2) over pixels
// and RGB channels.
//   bench_relmse test.exr ref.exr
#include <cmath>
#include <cstdio>

#include "image/image_io.h"

int main(int argc, char **argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s test ref\n", argv[0]);
    return 2;
  }
  lsc::Image a, r;
  std::string err;
  if (!lsc::ReadImage(argv[1], &a, &err, false) || !lsc::ReadImage(argv[2], &r, &err, false)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  a = lsc::ToRGB(a);
  r = lsc::ToRGB(r);
  if (a.width != r.width || a.height != r.height) {
    std::fprintf(stderr, "size mismatch %dx%d vs %dx%d\n", a.width, a.height, r.width, r.height);
    return 1;
  }
  double rel = 0, se = 0, ma = 0, mr = 0;
  size_t n = a.pixels.size();
  for (size_t i = 0; i < n; ++i) {
    double x = a.pixels[i], y = r.pixels[i];
    rel += (x - y) * (x - y) / (y * y + 1e-2);
    se += (x - y) * (x - y);
    ma += x;
    mr += y;
  }
  std::printf("relMSE %.5g RMSE %.5g mean %.5g ref mean %.5g\n", rel / double(n), std::sqrt(se / double(n)),
              ma / double(n), mr / double(n));
  return 0;
}
