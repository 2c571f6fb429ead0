#include "lsc/box_mean.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <vector>

namespace lsc {

void BoxMean(float *img, float *tmp, int W, int H, int C, int r) {
  tbb::parallel_for(0, H, [&](int y) {
    const float *in = img + size_t(y) * W * C;
    float *out = tmp + size_t(y) * W * C;
    std::vector<double> acc(size_t(C), 0.0);
    int cnt = 0;
    for (int x = 0; x <= std::min(r, W - 1); ++x, ++cnt)
      for (int c = 0; c < C; ++c) acc[size_t(c)] += in[x * C + c];
    for (int x = 0; x < W; ++x) {
      for (int c = 0; c < C; ++c) out[x * C + c] = float(acc[size_t(c)] / cnt);
      int add = x + r + 1, rem = x - r;
      if (add < W) {
        for (int c = 0; c < C; ++c) acc[size_t(c)] += in[add * C + c];
        ++cnt;
      }
      if (rem >= 0) {
        for (int c = 0; c < C; ++c) acc[size_t(c)] -= in[rem * C + c];
        --cnt;
      }
    }
  });
  // Vertical pass row by row over strips of columns (streams rows through
  // the cache; the same additions as a walk down each column).
  tbb::parallel_for(tbb::blocked_range<int>(0, W, 32), [&](const tbb::blocked_range<int> &cols) {
    const size_t x0 = size_t(cols.begin()) * C, len = size_t(cols.end() - cols.begin()) * C;
    const size_t row = size_t(W) * C;
    std::vector<double> acc(len, 0.0);
    int cnt = 0;
    for (int y = 0; y <= std::min(r, H - 1); ++y, ++cnt) {
      const float *in = tmp + size_t(y) * row + x0;
      for (size_t k = 0; k < len; ++k) acc[k] += in[k];
    }
    for (int y = 0; y < H; ++y) {
      float *out = img + size_t(y) * row + x0;
      for (size_t k = 0; k < len; ++k) out[k] = float(acc[k] / cnt);
      int add = y + r + 1, rem = y - r;
      if (add < H) {
        const float *in = tmp + size_t(add) * row + x0;
        for (size_t k = 0; k < len; ++k) acc[k] += in[k];
        ++cnt;
      }
      if (rem >= 0) {
        const float *in = tmp + size_t(rem) * row + x0;
        for (size_t k = 0; k < len; ++k) acc[k] -= in[k];
        --cnt;
      }
    }
  });
}

}  // namespace lsc
