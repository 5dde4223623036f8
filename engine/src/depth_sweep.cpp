#include "graspmap/sweep.hpp"

// --depths: every candidate posed, probed and scored at each standoff by the
// backend's own sweep, so that every backend and both layouts get exact
// probes at every depth (o = c - s n, spec section 3), then each candidate
// keeps its best depth per metric.
#include <algorithm>

namespace graspmap {

namespace depth_sweep_internal {

// Appends `block`'s candidates to `all` (a reserved vector).
template <class V>
void append(V& all, const V& block) {
  all.insert(all.end(), block.begin(), block.end());
}

}  // namespace depth_sweep_internal

SweepResult run_depth_sweep(const Grid& g, const Surface& s, const ProbeSetup& setup,
                            const std::vector<SelectedMetric>& metrics, const std::vector<uint32_t>& voxels,
                            const SweepOptions& opt) {
  using depth_sweep_internal::append;
  const size_t D = opt.depths.size();
  const uint64_t C = uint64_t(voxels.size()) * opt.rolls;
  SweepResult all;
  for (size_t d = 0; d < D; ++d) {
    SweepOptions one = opt;
    one.depths.clear();
    one.standoff = opt.depths[d];
    if (opt.progress)
      one.progress = [&opt, d, D](uint64_t done, uint64_t total) { opt.progress(d * total + done, D * total); };
    SweepResult r = run_sweep(g, s, setup, metrics, voxels, one);
    if (d == 0) {
      all.voxels = r.voxels;
      all.rolls = r.rolls;
      all.standoff = opt.standoff;
      all.depths = opt.depths;
      all.threads = r.threads;
      all.device = r.device;
      all.notes = r.notes;
      all.terms.reserve(D * C);
      all.scores.resize(metrics.size());
      for (auto& v : all.scores) v.reserve(D * C);
    }
    append(all.terms, r.terms);
    for (size_t m = 0; m < metrics.size(); ++m) append(all.scores[m], r.scores[m]);
    // Settled flags where a block has them; a block without any has none settled.
    if (!r.settled.empty() && all.settled.empty()) all.settled.assign(D * C, 0);
    if (!r.settled.empty()) std::copy(r.settled.begin(), r.settled.end(), all.settled.begin() + d * C);
    all.seconds += r.seconds;
    all.seconds_setup += r.seconds_setup;
    all.cpu_seconds += r.cpu_seconds;
    all.templated += r.templated;
    all.templates += r.templates;
    if (r.cancelled) {
      all.cancelled = true;
      break;
    }
  }
  return all;
}

void keep_best_depths(SweepResult& r) {
  if (r.depths.empty() || !r.best_depth.empty()) return;
  const uint64_t C = r.candidates();
  const uint32_t D = r.depth_blocks();
  r.best_depth.resize(r.scores.size());
  for (size_t m = 0; m < r.scores.size(); ++m) {
    std::vector<double>& all = r.scores[m];
    std::vector<double> best(all.begin(), all.begin() + C);
    std::vector<uint8_t>& depth = r.best_depth[m];
    depth.assign(C, 0);
    for (uint32_t d = 1; d < D; ++d)
      for (uint64_t c = 0; c < C; ++c)
        if (all[d * C + c] > best[c]) {  // strictly: ties keep the first listed depth
          best[c] = all[d * C + c];
          depth[c] = uint8_t(d);
        }
    all = std::move(best);
  }
}

}  // namespace graspmap
