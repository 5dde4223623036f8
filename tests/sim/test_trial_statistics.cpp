// summary.json's statistics against brute force and hand-computed values,
// with ties, one class only and unequal classes.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "graspmap/sim/trial_statistics.hpp"

namespace graspmap::sim {
namespace {

// Every (success, failure) pair: 1 when the success scores higher, 1/2 on a tie.
double brute_force_auc(const std::vector<double>& s, const std::vector<bool>& y) {
  double sum = 0, pairs = 0;
  for (size_t a = 0; a < s.size(); ++a)
    for (size_t b = 0; b < s.size(); ++b)
      if (y[a] && !y[b]) {
        sum += s[a] > s[b] ? 1 : (s[a] == s[b] ? 0.5 : 0);
        pairs += 1;
      }
  return sum / pairs;
}

TEST(TrialStatistics, AucCountsTiesOneHalf) {
  const std::vector<double> s = {0.9, 0.3, 0.3, 0.7, 0.0, 0.3, 0.7, 1.0, 0.0};
  const std::vector<bool> y = {true, false, true, false, false, true, true, true, true};
  ASSERT_TRUE(roc_auc(s, y).has_value());
  EXPECT_DOUBLE_EQ(*roc_auc(s, y), brute_force_auc(s, y));
  // Hand count: successes 0.9 0.3 0.3 0.7 1.0 0.0 against failures 0.3 0.7 0.0:
  // 3 + 1.5 + 1.5 + 2.5 + 3 + 0.5 = 12 of 18.
  EXPECT_DOUBLE_EQ(*roc_auc(s, y), 12.0 / 18.0);
}

TEST(TrialStatistics, AucIsNoneForOneOutcome) {
  EXPECT_FALSE(roc_auc({0.1, 0.5}, {true, true}).has_value());
  EXPECT_FALSE(roc_auc({0.1, 0.5}, {false, false}).has_value());
  EXPECT_FALSE(roc_auc({}, {}).has_value());
  EXPECT_EQ(*roc_auc({0.2, 0.2, 0.2}, {true, false, false}), 0.5);
  EXPECT_EQ(*roc_auc({0.1, 0.2}, {false, true}), 1.0);
  EXPECT_EQ(*roc_auc({0.1, 0.2}, {true, false}), 0.0);
}

TEST(TrialStatistics, SpearmanUsesAverageRanks) {
  // a's ranks: 1, 2.5, 2.5, 4; b's: 2, 1, 3.5, 3.5. Hand: sum of products of
  // centred ranks = (-1.5)(-0.5) + 0(-1.5) + 0(1) + 1.5(1) = 2.25; sum of
  // squares 4.5 and 4.5 -> 0.5.
  EXPECT_DOUBLE_EQ(*spearman({0.1, 0.4, 0.4, 0.8}, {0.5, 0.2, 0.9, 0.9}), 0.5);
  EXPECT_DOUBLE_EQ(*spearman({1, 2, 3}, {10, 20, 30}), 1.0);
  EXPECT_DOUBLE_EQ(*spearman({1, 2, 3}, {3, 2, 1}), -1.0);
  EXPECT_FALSE(spearman({0.3, 0.3, 0.3}, {0.1, 0.2, 0.3}).has_value());
  EXPECT_FALSE(spearman({0.3}, {0.1}).has_value());
}

TEST(TrialStatistics, TopKBreaksTiesByTrialOrder) {
  const std::vector<double> s = {0.5, 0.9, 0.5, 0.2, 0.9};
  const std::vector<bool> y = {false, true, true, true, false};
  EXPECT_DOUBLE_EQ(*top_k_success_rate(s, y, 1), 1.0);      // trial 1
  EXPECT_DOUBLE_EQ(*top_k_success_rate(s, y, 2), 0.5);      // 1, 4
  EXPECT_DOUBLE_EQ(*top_k_success_rate(s, y, 3), 1.0 / 3);  // 1, 4, 0
  EXPECT_DOUBLE_EQ(*top_k_success_rate(s, y, 50), 0.6);
  EXPECT_FALSE(top_k_success_rate({}, {}, 3).has_value());
}

TEST(TrialStatistics, BinsAreTenEqualWidthsOverZeroToOne) {
  EXPECT_EQ(score_bin(0.0), 0);
  EXPECT_EQ(score_bin(0.0999), 0);
  EXPECT_EQ(score_bin(0.1), 1);
  EXPECT_EQ(score_bin(0.3), 3);
  EXPECT_EQ(score_bin(0.95), 9);
  EXPECT_EQ(score_bin(1.0), 9);
  EXPECT_EQ(score_bin(-0.0), 0);
  const auto bins = score_bins({0.0, 0.05, 0.1, 1.0, 0.99, 0.5}, {false, true, true, true, false, false});
  ASSERT_EQ(bins.size(), 10u);
  EXPECT_EQ(bins[0].trials, 2u);
  EXPECT_EQ(bins[0].successes, 1u);
  EXPECT_EQ(bins[1].trials, 1u);
  EXPECT_EQ(bins[5].trials, 1u);
  EXPECT_EQ(bins[5].successes, 0u);
  EXPECT_EQ(bins[9].trials, 2u);
  EXPECT_EQ(bins[9].successes, 1u);
  EXPECT_EQ(bins[3].lo, 0.3);
  EXPECT_EQ(bins[3].hi, 0.4);
  EXPECT_EQ(bins[9].hi, 1.0);
}

TEST(TrialStatistics, NanScoresThrow) {
  EXPECT_THROW(roc_auc({std::nan("")}, {true}), std::invalid_argument);
  EXPECT_THROW(score_bins({0.1}, {true, false}), std::invalid_argument);
}

}  // namespace
}  // namespace graspmap::sim
