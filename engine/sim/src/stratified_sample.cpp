#include "graspmap/sim/stratified_sample.hpp"

#include <algorithm>
#include <numeric>

#include "graspmap/sim/trial_statistics.hpp"

namespace graspmap::sim {

uint64_t SplitMix64::next() {
  uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

uint64_t SplitMix64::below(uint64_t n) {
  const uint64_t limit = UINT64_MAX - UINT64_MAX % n;
  uint64_t x;
  do x = next();
  while (x >= limit);
  return x % n;
}

std::vector<size_t> stratified_quota(const std::vector<size_t>& available, size_t n) {
  std::vector<size_t> quota(available.size(), 0);
  size_t left = std::min(n, std::accumulate(available.begin(), available.end(), size_t(0)));
  while (left > 0) {
    size_t open = 0;
    for (size_t b = 0; b < available.size(); ++b) open += quota[b] < available[b] ? 1 : 0;
    const size_t share = left / open;
    if (share == 0) {
      for (size_t b = available.size(); b-- > 0 && left > 0;)
        if (quota[b] < available[b]) ++quota[b], --left;
      break;
    }
    for (size_t b = 0; b < available.size(); ++b) {
      const size_t add = std::min(share, available[b] - quota[b]);
      quota[b] += add;
      left -= add;
    }
  }
  return quota;
}

std::vector<size_t> stratified_sample(const std::vector<double>& scores, size_t n, uint64_t seed) {
  std::vector<std::vector<size_t>> bins(kScoreBins);
  for (size_t c = 0; c < scores.size(); ++c) bins[score_bin(scores[c])].push_back(c);
  std::vector<size_t> available;
  for (const auto& b : bins) available.push_back(b.size());
  const std::vector<size_t> quota = stratified_quota(available, n);

  SplitMix64 rng(seed);
  std::vector<size_t> picked;
  for (size_t b = 0; b < bins.size(); ++b) {
    std::vector<size_t>& pool = bins[b];
    for (size_t r = 0; r < quota[b]; ++r) {
      std::swap(pool[r], pool[r + rng.below(pool.size() - r)]);
      picked.push_back(pool[r]);
    }
  }
  std::sort(picked.begin(), picked.end());
  return picked;
}

}  // namespace graspmap::sim
