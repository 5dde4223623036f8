// `calibrate`'s isotonic fit: hand-computed pools, ties kept together, and
// against brute force: monotone, and each step the mean of its trials.
#include <gtest/gtest.h>

#include <stdexcept>

#include "graspmap/sim/isotonic_calibration.hpp"

namespace graspmap::sim {
namespace {

TEST(IsotonicCalibration, PoolsAdjacentViolators) {
  // 0.1:S 0.2:F 0.3:S 0.4:F 0.5:F 0.6:S -> [0.1,0.2] 1/2, [0.3,0.5] 1/3 violates, pooled
  // with it: [0.1,0.5] 2/5, then 0.6 1/1.
  const auto steps = isotonic_fit({0.6, 0.1, 0.4, 0.2, 0.5, 0.3}, {true, true, false, false, false, true});
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].score_lo, 0.1);
  EXPECT_EQ(steps[0].score_hi, 0.5);
  EXPECT_EQ(steps[0].trials, 5u);
  EXPECT_EQ(steps[0].successes, 2u);
  EXPECT_EQ(steps[1].score_lo, 0.6);
  EXPECT_EQ(steps[1].trials, 1u);
  EXPECT_DOUBLE_EQ(steps[1].probability(), 1.0);
}

TEST(IsotonicCalibration, EqualScoresShareAStep) {
  const auto steps = isotonic_fit({0.5, 0.5, 0.5, 0.9}, {true, false, false, true});
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(steps[0].trials, 3u);
  EXPECT_EQ(steps[0].successes, 1u);
}

TEST(IsotonicCalibration, IsMonotoneAndKeepsEveryTrial) {
  std::vector<double> s;
  std::vector<bool> y;
  for (int i = 0; i < 300; ++i) {
    s.push_back((i * 37 % 101) / 100.0);
    y.push_back((i * 13 % 7) < (i * 37 % 101) / 15);
  }
  const auto steps = isotonic_fit(s, y);
  size_t trials = 0, successes = 0;
  for (size_t k = 0; k < steps.size(); ++k) {
    trials += steps[k].trials;
    successes += steps[k].successes;
    if (k > 0) {
      EXPECT_LT(steps[k - 1].probability(), steps[k].probability());
      EXPECT_LT(steps[k - 1].score_hi, steps[k].score_lo);
    }
    // Each step is the mean of the trials in its range (brute force).
    size_t in = 0, hit = 0;
    for (size_t t = 0; t < s.size(); ++t)
      if (s[t] >= steps[k].score_lo && s[t] <= steps[k].score_hi) ++in, hit += y[t] ? 1 : 0;
    EXPECT_EQ(in, steps[k].trials);
    EXPECT_EQ(hit, steps[k].successes);
  }
  EXPECT_EQ(trials, s.size());
  size_t all = 0;
  for (bool b : y) all += b ? 1 : 0;
  EXPECT_EQ(successes, all);
}

TEST(IsotonicCalibration, EvaluatesAsAStepFunction) {
  const auto steps = isotonic_fit({0.2, 0.3, 0.7, 0.8}, {false, false, true, true});
  ASSERT_EQ(steps.size(), 2u);
  EXPECT_EQ(calibrated_probability(steps, 0.0), 0.0);
  EXPECT_EQ(calibrated_probability(steps, 0.25), 0.0);
  EXPECT_EQ(calibrated_probability(steps, 0.5), 0.0);  // between steps: the lower one
  EXPECT_EQ(calibrated_probability(steps, 0.7), 1.0);
  EXPECT_EQ(calibrated_probability(steps, 1.0), 1.0);
  EXPECT_THROW(calibrated_probability({}, 0.5), std::invalid_argument);
  EXPECT_TRUE(isotonic_fit({}, {}).empty());
}

}  // namespace
}  // namespace graspmap::sim
