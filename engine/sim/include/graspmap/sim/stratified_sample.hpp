// `--candidates sample:N` (spec section 3): N candidates drawn from the map,
// stratified by score over the ten bins of score_bin, with counts per bin as
// equal as the bins allow, from a seeded generator of its own (the standard
// library's distributions differ between implementations).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace graspmap::sim {

// Sebastiano Vigna's SplitMix64.
class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t next();
  // Uniform in [0, n) for n > 0, without modulo bias (rejection).
  uint64_t below(uint64_t n);

 private:
  uint64_t state_;
};

// How many of each bin to draw: N spread evenly over the bins that still
// have candidates, a bin that runs out giving its share to the others; the
// last few that do not divide evenly go to the highest-scoring bins first
// (the rare, well-scored candidates are what the top-K statistics need).
std::vector<size_t> stratified_quota(const std::vector<size_t>& available, size_t n);

// Indices into `scores`, ascending; all of them when n >= scores.size().
// Within a bin the draw is a partial Fisher-Yates shuffle of its indices.
std::vector<size_t> stratified_sample(const std::vector<double>& scores, size_t n, uint64_t seed);

}  // namespace graspmap::sim
