// How well a score predicts the trials (summary.json, spec section 4):
// ROC AUC against success, Spearman against the held fraction, the success
// rate of the top K, and counts per score bin. Inputs are parallel arrays,
// one entry per trial; a NaN score throws std::invalid_argument.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

namespace graspmap::sim {

// The Mann-Whitney statistic: the probability that a successful trial
// outscores a failed one, ties counted one half; none when every trial
// shares one outcome.
std::optional<double> roc_auc(const std::vector<double>& scores, const std::vector<bool>& success);

// Pearson's correlation of the average ranks (ties share their mean rank);
// none when either side is constant or there are fewer than two trials.
std::optional<double> spearman(const std::vector<double>& a, const std::vector<double>& b);

// The success rate of the k highest scores (ties broken by trial order, the
// first first); k larger than the trials takes them all; none for no trials.
std::optional<double> top_k_success_rate(const std::vector<double>& scores, const std::vector<bool>& success,
                                         size_t k);

constexpr int kScoreBins = 10;

struct ScoreBin {
  double lo = 0, hi = 0;
  size_t trials = 0, successes = 0;
};

// The bin of a score among ten equal-width bins over [0, 1]: the last bin
// whose lower edge b / 10 is at most the score (1 falls in the last bin;
// scores outside [0, 1] in the nearest end bin).
int score_bin(double score);

std::vector<ScoreBin> score_bins(const std::vector<double>& scores, const std::vector<bool>& success);

}  // namespace graspmap::sim
