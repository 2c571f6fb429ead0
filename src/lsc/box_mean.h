// BoxMean: the mean over a (2 r + 1)^2 window, clipped at the image's
// borders (each output the mean of the window's pixels inside the image), of
// an image with C interleaved channels. Separable running sums in double
// (the values it averages can span many orders of magnitude), parallel.
// Used by the ChangeEstimator's window statistics and by the equal-quality
// time's normalisation reference.
#pragma once

namespace lsc {

// In place: img (W * H * C floats) becomes its box mean; tmp has the same size.
void BoxMean(float *img, float *tmp, int W, int H, int C, int r);

}  // namespace lsc
