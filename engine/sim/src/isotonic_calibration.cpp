#include "graspmap/sim/isotonic_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace graspmap::sim {

namespace isotonic_internal {

// Whether block a's rate is at least block b's, compared exactly
// (s_a / t_a >= s_b / t_b as integers): equal neighbours are pooled too, so
// that every step says something the one before it does not.
bool not_below(const CalibrationStep& a, const CalibrationStep& b) {
  return (unsigned long long)a.successes * b.trials >= (unsigned long long)b.successes * a.trials;
}

// One block per distinct score, ascending.
std::vector<CalibrationStep> blocks_by_score(const std::vector<double>& scores, const std::vector<bool>& success) {
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] < scores[b]; });
  std::vector<CalibrationStep> blocks;
  for (size_t t : order) {
    if (blocks.empty() || blocks.back().score_hi != scores[t]) blocks.push_back({scores[t], scores[t], 0, 0});
    ++blocks.back().trials;
    blocks.back().successes += success[t] ? 1 : 0;
  }
  return blocks;
}

}  // namespace isotonic_internal

std::vector<CalibrationStep> isotonic_fit(const std::vector<double>& scores, const std::vector<bool>& success) {
  if (scores.size() != success.size()) throw std::invalid_argument("isotonic fit: arrays of different lengths");
  for (double s : scores)
    if (std::isnan(s)) throw std::invalid_argument("isotonic fit: a score is NaN");
  std::vector<CalibrationStep> pooled;
  for (const CalibrationStep& b : isotonic_internal::blocks_by_score(scores, success)) {
    pooled.push_back(b);
    while (pooled.size() > 1 && isotonic_internal::not_below(pooled[pooled.size() - 2], pooled.back())) {
      CalibrationStep& left = pooled[pooled.size() - 2];
      left.score_hi = pooled.back().score_hi;
      left.trials += pooled.back().trials;
      left.successes += pooled.back().successes;
      pooled.pop_back();
    }
  }
  return pooled;
}

double calibrated_probability(const std::vector<CalibrationStep>& steps, double score) {
  if (steps.empty()) throw std::invalid_argument("calibration: no steps");
  auto after = std::upper_bound(steps.begin(), steps.end(), score,
                                [](double s, const CalibrationStep& step) { return s < step.score_lo; });
  return (after == steps.begin() ? steps.front() : *(after - 1)).probability();
}

}  // namespace graspmap::sim
