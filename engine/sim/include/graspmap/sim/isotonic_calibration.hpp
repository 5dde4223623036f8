// `graspmap calibrate`: a monotone map from score to success
// probability, by isotonic regression (pool adjacent violators), each step
// with the trials behind it.
#pragma once

#include <cstddef>
#include <vector>

namespace graspmap::sim {

// One step of the fit: the trials whose scores lie in [score_lo, score_hi]
// share the probability successes / trials.
struct CalibrationStep {
  double score_lo = 0, score_hi = 0;
  size_t trials = 0, successes = 0;
  double probability() const { return double(successes) / double(trials); }
};

// Steps in ascending score order with strictly increasing probability
// (neighbours of equal rate are pooled); equal scores always share a step. Empty input gives no steps; a NaN score throws
// std::invalid_argument.
std::vector<CalibrationStep> isotonic_fit(const std::vector<double>& scores, const std::vector<bool>& success);

// The fitted probability of a score: the step whose range holds it, between
// two steps the lower one's, below the first the first's, above the last the
// last's. Throws std::invalid_argument for no steps.
double calibrated_probability(const std::vector<CalibrationStep>& steps, double score);

}  // namespace graspmap::sim
