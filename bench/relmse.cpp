// Prints relMSE / RMSE / means of a test image against a reference, with the
// formula of refs/README.md: relMSE = mean (x-r)^2 / (r^2 + 1e-2) over pixels
// and RGB channels. With a grid NX NY, also the per channel mean of the test
// image over the reference's in each of NX x NY cells, in percent (where a
// systematic difference is: one object of a grid of test objects).
//   bench_relmse test.exr ref.exr [NX NY]
#include <cmath>
#include <algorithm>
#include <cstdio>
#include <cstdlib>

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
  if (argc >= 5) {
    const int nx = std::max(1, std::atoi(argv[3])), ny = std::max(1, std::atoi(argv[4]));
    for (int cy = 0; cy < ny; ++cy) {
      for (int cx = 0; cx < nx; ++cx) {
        double sa[3] = {0, 0, 0}, sr[3] = {0, 0, 0};
        for (int y = cy * r.height / ny; y < (cy + 1) * r.height / ny; ++y)
          for (int x = cx * r.width / nx; x < (cx + 1) * r.width / nx; ++x)
            for (int c = 0; c < 3; ++c) {
              sa[c] += a.At(x, y, c);
              sr[c] += r.At(x, y, c);
            }
        std::printf("%s", cx ? " |" : "");
        for (int c = 0; c < 3; ++c) std::printf(" %+6.2f", sr[c] != 0 ? 100 * (sa[c] / sr[c] - 1) : 0.0);
      }
      std::printf("\n");
    }
  }
  return 0;
}
