// Equal-quality render time: how much sooner a reduced scene reaches the
// quality the original reaches at its own settings.
//
// Quality is pbrt's relMSE against the original's noise-free image I:
// mean over pixels and channels of (X - I)^2 / (I^2 + 0.01). A render of n
// samples per pixel has error v / n + b^2: v is the per-sample variance (in
// those units) and b^2 the squared change the reduction makes (0 for the
// original). The original at its N samples reaches v_O / N; the reduced
// scene needs n = v_R / (v_O / N - b^2) samples for that, so with per-sample
// costs c:
//
//   speed-up = N c_O / (n c_R) = (v_O c_O) / (v_R c_R) x (1 - b^2 N / v_O)
//
// (0 when b^2 >= v_O / N: the reduced scene never gets there). v comes from
// K >= 2 renders of N samples with different seeds: the per-pixel sample
// variance over the seeds, which is the variance of the render the user
// gets at N samples whatever the sampler. (A render's two half-sample sets
// would give Var X = E (A - B)^2 / 4 from one render, but with QMC samplers
// the halves are not independent draws of N / 2 samples: the second half
// fills the first half's gaps, and that estimate is off by a factor that
// differs between scenes: bench_speedup measured +30 % on the demo.)
// c is CPU seconds of the render phase per sample per pixel. Both are
// measured: by pilot renders for the LSC's prediction, by the verification
// renders for the measured value. The confidence interval
// combines the standard errors of the variances (VarianceOverSeeds), of
// b^2, and of the timing (log-normal, relative sd `timingSd`), by the delta
// method on log(speed-up).
//
// The standard error of v is taken over the SEEDS, not the pixels. The
// quasi-random samplers (halton, sobol, 02sequence, maxmindist) are
// randomised by one scramble per seed for the whole image, so a seed's
// error is correlated over every pixel: the demo at 8 spp with halton
// varies v by 28 % (relative sd) between pairs of seeds, where the spread
// over its 76800 pixels claims 2.4 % (with the random sampler the two
// agree: 0.97x). The leave-one-seed-out jackknife sees that correlation
// whatever its shape; with K - 1 degrees of freedom it is itself noisy, so
// it is taken on log v (the scale of the intervals) and scaled by
// t_{K-1} / 1.96 (95 % intervals, the only level the LSC builds on it).
// It needs K >= 3 renders: the LSC's pilots and its verification render at
// least three seeds of each light set. Coverage (unit/lsc_equal_quality_test:
// a quarter of the variance image-wide, as in the demo): 86 % with 3 seeds,
// 81 % with 4 (nominal 95 %; the pixels' spread alone gave 17-23 %); with
// independent pixels 99 %.
#pragma once
#include <vector>

#include "film/light_group_image.h"

namespace lsc {

struct RenderVariance {
  double perSample = 0;  // v: relMSE-normalised variance of one sample per pixel
  // Its standard error: over the seeds where there are K >= 3 (the larger
  // of that and the pixels' spread), else over the pixels as independent,
  // which the quasi-random samplers' image-wide scramble makes far too
  // small (see above).
  double se = 0;
  int seeds = 0;  // K (0: from one render's halves)
};
// v of a two-half render against the reference image (width*height*3).
RenderVariance VarianceFromHalves(const LightGroupImage &render, const std::vector<float> &reference);
// v from K >= 2 renders (linear RGB, width*height*3 each) of `spp` samples
// per pixel with different seeds, normalised by the reference as above;
// se as in RenderVariance.
RenderVariance VarianceOverSeeds(const std::vector<std::vector<float>> &renders, const std::vector<float> &reference,
                                 double spp);

// The image relMSE is normalised by when no noise-free one exists: the
// merged search buffers, box-filtered over (2 r + 1)^2 pixels. The buffers
// are noisy, and 1 / (I^2 + 0.01) of a noisy I weights the pixels that
// noise made dark too much; the filter trades that for a little blur at
// edges (the normalisation only weights pixels, it does not add error).
std::vector<float> NormalisationReference(const std::vector<float> &image, int width, int height, int radius = 2);

// The two-sided 95 % quantile of Student's t with `dof` degrees of freedom
// (dof >= 1; 1.96 in the limit).
double StudentT95(int dof);

struct Speedup {
  double value = 0, low = 0, high = 0;
};
// The formula above; N = the original's samples per pixel; z = two-sided
// normal quantile of the interval (1.96 = 95 %).
Speedup EqualQualitySpeedup(const RenderVariance &original, double costOriginal, const RenderVariance &reduced,
                            double costReduced, double bias2, double bias2Se, double N, double timingSd, double z);

}  // namespace lsc
