#include "graspmap/sim/trial_statistics.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace graspmap::sim {

namespace trial_statistics_internal {

void require_scores(const std::vector<double>& scores, size_t n) {
  if (scores.size() != n) throw std::invalid_argument("trial statistics: arrays of different lengths");
  for (double s : scores)
    if (std::isnan(s)) throw std::invalid_argument("trial statistics: a score is NaN");
}

// Trial indices by ascending value, ties in trial order.
std::vector<size_t> ascending(const std::vector<double>& v) {
  std::vector<size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return v[a] < v[b]; });
  return order;
}

// Ranks 1..n; a run of equal values shares the mean of its ranks.
std::vector<double> average_ranks(const std::vector<double>& v) {
  const std::vector<size_t> order = ascending(v);
  std::vector<double> rank(v.size());
  for (size_t first = 0; first < order.size();) {
    size_t last = first;
    while (last + 1 < order.size() && v[order[last + 1]] == v[order[first]]) ++last;
    const double mean = (double(first + 1) + double(last + 1)) / 2;
    for (size_t r = first; r <= last; ++r) rank[order[r]] = mean;
    first = last + 1;
  }
  return rank;
}

}  // namespace trial_statistics_internal

std::optional<double> roc_auc(const std::vector<double>& scores, const std::vector<bool>& success) {
  using namespace trial_statistics_internal;
  require_scores(scores, success.size());
  const std::vector<size_t> order = ascending(scores);
  // Twice the Mann-Whitney count, an exact integer: 2 per (success, failure)
  // pair the success outscores, 1 per tie.
  unsigned long long twice = 0, failures_below = 0, positives = 0, negatives = 0;
  for (size_t first = 0; first < order.size();) {
    size_t last = first, pos = 0, neg = 0;
    while (last < order.size() && scores[order[last]] == scores[order[first]]) {
      (success[order[last]] ? pos : neg) += 1;
      ++last;
    }
    twice += 2 * pos * failures_below + pos * neg;
    failures_below += neg;
    positives += pos;
    negatives += neg;
    first = last;
  }
  if (positives == 0 || negatives == 0) return std::nullopt;
  return double(twice) / (2.0 * double(positives) * double(negatives));
}

std::optional<double> spearman(const std::vector<double>& a, const std::vector<double>& b) {
  using namespace trial_statistics_internal;
  require_scores(a, b.size());
  require_scores(b, a.size());
  if (a.size() < 2) return std::nullopt;
  const std::vector<double> ra = average_ranks(a), rb = average_ranks(b);
  const double mean = (double(a.size()) + 1) / 2;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    sab += (ra[i] - mean) * (rb[i] - mean);
    saa += (ra[i] - mean) * (ra[i] - mean);
    sbb += (rb[i] - mean) * (rb[i] - mean);
  }
  if (saa == 0 || sbb == 0) return std::nullopt;
  return sab / std::sqrt(saa * sbb);
}

std::optional<double> top_k_success_rate(const std::vector<double>& scores, const std::vector<bool>& success,
                                         size_t k) {
  trial_statistics_internal::require_scores(scores, success.size());
  if (scores.empty() || k == 0) return std::nullopt;
  std::vector<size_t> order(scores.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return scores[a] > scores[b]; });
  const size_t take = std::min(k, order.size());
  size_t hits = 0;
  for (size_t r = 0; r < take; ++r) hits += success[order[r]] ? 1 : 0;
  return double(hits) / double(take);
}

int score_bin(double score) {
  int bin = 0;
  for (int b = 1; b < kScoreBins; ++b)
    if (score >= double(b) / kScoreBins) bin = b;
  return bin;
}

std::vector<ScoreBin> score_bins(const std::vector<double>& scores, const std::vector<bool>& success) {
  trial_statistics_internal::require_scores(scores, success.size());
  std::vector<ScoreBin> bins(kScoreBins);
  for (int b = 0; b < kScoreBins; ++b) {
    bins[b].lo = double(b) / kScoreBins;
    bins[b].hi = double(b + 1) / kScoreBins;
  }
  for (size_t t = 0; t < scores.size(); ++t) {
    ScoreBin& bin = bins[score_bin(scores[t])];
    ++bin.trials;
    bin.successes += success[t] ? 1 : 0;
  }
  return bins;
}

}  // namespace graspmap::sim
