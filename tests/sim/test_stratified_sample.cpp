// `sample:N`: per-bin quotas as equal as the bins allow, a seeded draw that
// is the same every time, and SplitMix64's reference output.
#include <gtest/gtest.h>

#include <set>

#include "graspmap/sim/stratified_sample.hpp"
#include "graspmap/sim/trial_statistics.hpp"

namespace graspmap::sim {
namespace {

TEST(StratifiedSample, SplitMix64MatchesTheReference) {
  SplitMix64 r(0);
  EXPECT_EQ(r.next(), 0xe220a8397b1dcdafULL);
  EXPECT_EQ(r.next(), 0x6e789e6aa1b965f4ULL);
  EXPECT_EQ(r.next(), 0x06c45d188009454fULL);
}

TEST(StratifiedSample, QuotasAreAsEqualAsTheBinsAllow) {
  EXPECT_EQ(stratified_quota({10, 10, 10, 10, 10, 10, 10, 10, 10, 10}, 30),
            (std::vector<size_t>{3, 3, 3, 3, 3, 3, 3, 3, 3, 3}));
  // Bins that run out give their share to the others; the remainder goes to the highest bins.
  // 20 over four bins: 5 each, two bins hold fewer (1, 2); the 7 left over the
  // two still open: 3 each; the last one to the highest bin.
  EXPECT_EQ(stratified_quota({100, 1, 0, 0, 0, 0, 0, 2, 0, 50}, 20), (std::vector<size_t>{8, 1, 0, 0, 0, 0, 0, 2, 0, 9}));
  EXPECT_EQ(stratified_quota({5, 5, 5}, 7), (std::vector<size_t>{2, 2, 3}));
  EXPECT_EQ(stratified_quota({5, 5, 5}, 100), (std::vector<size_t>{5, 5, 5}));
  EXPECT_EQ(stratified_quota({0, 0}, 3), (std::vector<size_t>{0, 0}));
}

std::vector<double> map_scores() {
  std::vector<double> s;
  for (int i = 0; i < 500; ++i) s.push_back(i % 3 == 0 ? 0.0 : (i % 7) / 7.0 + (i % 11 == 0 ? 0.1 : 0.0));
  s.push_back(1.0);
  return s;
}

TEST(StratifiedSample, IsSeededDeterministicAndStratified) {
  const std::vector<double> s = map_scores();
  const auto a = stratified_sample(s, 40, 1), b = stratified_sample(s, 40, 1), c = stratified_sample(s, 40, 2);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  ASSERT_EQ(a.size(), 40u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::set<size_t>(a.begin(), a.end()).size(), a.size());
  std::vector<size_t> available(kScoreBins, 0), drawn(kScoreBins, 0);
  for (double x : s) ++available[score_bin(x)];
  for (size_t i : a) ++drawn[score_bin(s[i])];
  EXPECT_EQ(drawn, stratified_quota(available, 40));
}

TEST(StratifiedSample, TakesEverythingWhenAskedForMore) {
  const std::vector<double> s = {0.3, 0.0, 0.9};
  EXPECT_EQ(stratified_sample(s, 10, 7), (std::vector<size_t>{0, 1, 2}));
  EXPECT_TRUE(stratified_sample(s, 0, 7).empty());
}

}  // namespace
}  // namespace graspmap::sim
