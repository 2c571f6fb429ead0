// GeneticScaleOptimizer ("ga"): the thesis's genetic algorithm, reproduced as
// issue 4 describes it, so that its results can be compared with "sparse".
//
// Chromosome: one gene per free light group (fixed groups stay at 1 and are
// not genes).
//  * Binary mode: genes 0/1, all start at 1; mutation flips one random gene.
//  * Float mode (the thesis's "include light-group scales"): genes start at
//    the scene's scales (1 = as rendered); mutation adds or subtracts a
//    uniform random value in [0, maxMutationStep] to one random gene; when
//    the gene was below 0.8 the result is capped at 1 (our reading of "only
//    up to 1 when the value is below 0.8": a dimmed light may come back to
//    its original intensity but not beyond); negative results become 0 and
//    results below snapToZero snap to 0 (the light is off).
//  * Crossover: one-point; the child takes genes [0, cut) from one parent and
//    [cut, n) from the other, cut uniform in [1, n-1].
//  * Generation: sort by fitness (lower is better); the best individual is
//    kept unchanged (elitism); every other individual is altered with
//    probability alteredFraction (0.8: "up to 80 % of the rest altered"),
//    each altered one replaced, at random with probability
//    mutationProbability, by a mutated copy of a parent or by the crossover of
//    two parents; parents are picked by binary tournament among the current
//    population. Individuals not altered survive as they are.
//  * Optional: every 5th chromosome (index 4, 9, 14, ...) starts random
//    (binary: each gene 0/1 with probability 1/2; float: uniform [0, 1]).
//  * Fitness = weightLightcount * (lights on) + weightDifference * difference
//    when difference < threshold, else the maximum value (DBL_MAX).
//    difference = "simple difference" (mean |Y_T - Y_C|) or "mean squared
//    error" (mean (Y_T - Y_C)^2) of display luminance (metrics.h: Rec. 709
//    luminance, exposure, clamp, sRGB curve, in [0, 1]); the threshold applies
//    to the chosen difference.
//  * Seeded std::mt19937_64: same options and seed, same result (fitness
//    evaluation runs in parallel but is pure; all random draws are made on
//    one thread in a fixed order).
//
// Defaults that are OUR choices (the thesis's exact numbers are not given in
// the issue): weightLightcount = 1, weightDifference = 100, threshold = 0.01
// (1 % of display range, ~2.5 of 255 grey levels, for simple difference;
// use ~1e-4 for MSE), maxMutationStep = 1 (one subtraction turns a light off
// with probability 0.1: the thesis's light counts fall at about that pace), snapToZero = 0.1,
// mutationProbability = 0.5. With these a light is always worth more than any
// admissible difference (100 * 0.01 = 1 light).
//
// Speed: fitness is evaluated on box-downsampled luminance buffers of at
// most fitnessMaxPixels pixels (default 20000: 640x480 -> 160x120); the
// final best individual is checked at full resolution (true bounds and the
// thesis difference) and reported.
//
// The thesis's proposed speed-up (skipEssentialLights): a gene whose light
// alone breaks the threshold is never mutated and stays 1. In binary mode
// "alone" = switching it off with all others on. In float mode the others may
// compensate (a coincident duplicate at scale 2), so a light is only skipped
// when also the least-squares refit of all other lights (on the GA's own
// luminance data) without it breaks the threshold.
#pragma once
#include <cstdint>
#include <string>

#include "lsc/scale_optimizer.h"

namespace lsc {

struct GeneticOptions {
  enum class Mode { Binary, Float };
  enum class Difference { Simple, MeanSquared };
  Mode mode = Mode::Float;
  int populationSize = 15;       // thesis setting
  int generations = 1000;        // thesis: 100, 500, 1000
  double weightLightcount = 1.0;
  double weightDifference = 100.0;
  double threshold = 0.01;
  Difference difference = Difference::Simple;
  float maxMutationStep = 1.0f;
  float snapToZero = 0.1f;
  double mutationProbability = 0.5;
  double alteredFraction = 0.8;
  bool randomEvery5th = false;
  bool skipEssentialLights = true;
  uint64_t seed = 1;
  size_t fitnessMaxPixels = 20000;
  ProgressCallback progress;     // after every generation

  // Applies one of the "ga-*" settings (ScaleOptimizerRegistry entry "ga").
  // Throws std::invalid_argument naming it on a malformed value.
  void Apply(const std::string &name, const std::string &value);
};

class GeneticScaleOptimizer : public ScaleOptimizer {
 public:
  explicit GeneticScaleOptimizer(GeneticOptions options = {}) : options_(std::move(options)) {}
  // trace: one entry per generation (best fitness, its lights on, its
  // difference). The solution's metrics are the true full-resolution ones.
  ScaleSolution Solve(const ScaleProblem &problem) const override;

 private:
  GeneticOptions options_;
};

}  // namespace lsc
