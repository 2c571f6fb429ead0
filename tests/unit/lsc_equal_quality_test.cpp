// The equal-quality variance's standard error (lsc/equal_quality_time.h)
// where a seed's error is shared by every pixel, as the quasi-random
// samplers' one scramble per seed makes it.
#include <doctest/doctest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "lsc/equal_quality_time.h"

using namespace lsc;

namespace {

// K renders of a W x H image: I + a g_s h_p + b e_sp per channel, with g_s
// one draw per render (the image-wide part), h_p a fixed pattern and e_sp
// independent per pixel. The true per-pixel variance is a^2 h_p^2 + b^2.
struct CorrelatedRenders {
  std::vector<std::vector<float>> renders;
  double trueV = 0;  // relMSE-normalised, as VarianceOverSeeds at spp 1
};

CorrelatedRenders MakeRenders(int K, uint64_t seed, double a, double b, const std::vector<float> &image,
                              const std::vector<float> &pattern) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n01;
  CorrelatedRenders out;
  const size_t n = image.size();
  for (int k = 0; k < K; ++k) {
    const double g = n01(rng);
    std::vector<float> r(n);
    for (size_t i = 0; i < n; ++i) r[i] = float(image[i] + a * g * pattern[i] + b * n01(rng));
    out.renders.push_back(std::move(r));
  }
  for (size_t i = 0; i < n; ++i)
    out.trueV += (a * a * pattern[i] * pattern[i] + b * b) / (double(image[i]) * image[i] + 0.01);
  out.trueV /= double(n);
  return out;
}

}  // namespace

TEST_CASE("lsc equal quality: Student's t quantiles") {
  CHECK(StudentT95(1) == doctest::Approx(12.706).epsilon(1e-3));
  CHECK(StudentT95(4) == doctest::Approx(2.776).epsilon(1e-3));
  CHECK(StudentT95(11) == doctest::Approx(2.201).epsilon(2e-3));
  CHECK(StudentT95(30) == doctest::Approx(2.042).epsilon(2e-3));
  CHECK(StudentT95(100000) == doctest::Approx(1.96).epsilon(1e-3));
  for (int d = 1; d < 60; ++d) CHECK(StudentT95(d + 1) < StudentT95(d));
}

// 300 trials of K = 3 and 4 renders at 48 x 32. The interval is used in
// log space (EqualQualitySpeedup: log v +- 1.96 se / v). The image-wide
// part is a quarter of the variance, which spreads v over pairs of seeds by
// about 30 % (relative sd), as the demo's halton renders (28 %). Nominal
// 95 %; measured 86 % (K = 3) and 81 % (K = 4): a jackknife of so few seeds
// under-covers a variance whose estimate is this skewed even with the t
// quantile (a simulation of the same mixture in numpy gives 84 % and 82 %),
// so the bound is 75 %. The pixels' spread alone, the se before, covers in
// 17-23 %. Without an image-wide part (a = 0) the pixels' se is right: at
// least 90 %, and the seeds' se no wider than the t quantile makes it.
TEST_CASE("lsc equal quality: the variance's interval covers it when a seed's error is image-wide") {
  const int W = 48, H = 32, trials = 300;
  std::vector<float> image(size_t(W) * H * 3), pattern(image.size());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<float> u(0.2f, 1.f);
  for (size_t i = 0; i < image.size(); ++i) {
    image[i] = u(rng);
    pattern[i] = 0.3f * image[i] * (0.5f + u(rng));
  }
  struct Case {
    double a, b;
    std::string name;
  };
  for (const int K : {3, 4})
    for (const Case &c : {Case{1.0, 0.32, "a quarter image-wide"}, Case{0.0, 0.3, "independent pixels"}}) {
      int covered = 0, pixelCovered = 0;
      double seRatio = 0;
      for (int t = 0; t < trials; ++t) {
        const CorrelatedRenders r = MakeRenders(K, 1000 + uint64_t(t), c.a, c.b, image, pattern);
        const RenderVariance v = VarianceOverSeeds(r.renders, image, 1);
        REQUIRE(v.seeds == K);
        covered += std::fabs(std::log(v.perSample / r.trueV)) <= 1.96 * v.se / v.perSample;
        // The pixels' spread alone, as before the seeds counted.
        double sum = 0, sum2 = 0;
        const size_t n = image.size() / 3;
        for (size_t p = 0; p < n; ++p) {
          double x = 0;
          for (int ch = 0; ch < 3; ++ch) {
            const size_t i = 3 * p + size_t(ch);
            double m = 0, m2 = 0;
            for (const auto &img : r.renders) m += img[i];
            m /= K;
            for (const auto &img : r.renders) m2 += (img[i] - m) * (img[i] - m);
            x += m2 / (K - 1) / (double(image[i]) * image[i] + 0.01);
          }
          x /= 3;
          sum += x;
          sum2 += x * x;
        }
        const double mean = sum / double(n),
                     pixelSe = std::sqrt(std::max(0.0, sum2 / double(n) - mean * mean) / double(n));
        CHECK(mean == doctest::Approx(v.perSample).epsilon(1e-9));
        pixelCovered += std::fabs(std::log(mean / r.trueV)) <= 1.96 * pixelSe / mean;
        seRatio += v.se / pixelSe / trials;
      }
      MESSAGE(c.name << ", K = " << K << ": covered " << covered << " of " << trials << " (pixels' se alone "
                     << pixelCovered << "); se / pixels' se " << seRatio);
      CHECK(covered >= int((c.a > 0 ? 0.75 : 0.9) * trials));
      if (c.a > 0) {
        CHECK(pixelCovered < int(0.5 * trials));  // what the old se gave: the test can tell them apart
      } else {
        CHECK(seRatio < 1.3 * StudentT95(K - 1) / 1.96);  // independent pixels: not wider than the t quantile's
      }
    }
}
