// The sweep: every candidate (surface voxel x roll) posed, probed and scored
// by every selected metric, in parallel over surface voxels with OpenMP.
// Results go into pre-sized arrays by index, so no thread count changes a bit.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "graspmap/grid_layout.hpp"
#include "graspmap/huge_page_allocator.hpp"
#include "graspmap/metric_set.hpp"
#include "graspmap/normals.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

// Which backend sweeps (engine/backends/): the row-span fast path, the plain
// reference path (every voxel centre of each box's bounding box tested, one
// liboctomap search per lookup and per ray cell), or the same probes and
// formulas in CUDA kernels.
enum class Backend { Cpu, Reference, Cuda };
const char* backend_name(Backend b);

struct SweepOptions {
  Backend backend = Backend::Cpu;
  uint32_t rolls = 4;
  double standoff = 0;
  // Standoffs scored for every candidate (--depths), in the order given;
  // empty: `standoff` alone. run_sweep then sweeps once per depth.
  std::vector<double> depths;
  int threads = 0;                   // 0: all cores
  const std::atomic<bool>* cancel = nullptr;
  uint64_t device_batch_voxels = 0;  // cuda: voxels per device batch (0: sized to the free memory)
  // cpu: count every term of every candidate. Off, a candidate whose
  // collisions settle every selected score at +0 (ScoreFloor) stops there:
  // the same scores and maps, cheaper; its terms are then not all counted
  // (SweepResult::settled).
  bool exact_terms = false;
  // cpu: count the boxes of a candidate whose normal many swept voxels
  // share through that orientation's SpanTemplate (the same terms).
  bool span_templates = true;
  // Called from one thread now and then with (candidates done, total).
  std::function<void(uint64_t, uint64_t)> progress;
  // The target as a rigid body, for a metric of GM_NEEDS_CONTACTS
  // (gm_contact_geometry); a radius of 0: not known.
  Vec3 centre_of_mass;
  double radius_of_gyration = 0;
};

// A sweep's terms: large, written once, in huge pages where the kernel
// grants them (huge_page_allocator.hpp).
using TermsVector = std::vector<ProbeTerms, HugePageAllocator<ProbeTerms>>;

struct SweepResult {
  std::vector<uint32_t> voxels;      // surface indices scored, ascending
  uint32_t rolls = 0;
  double standoff = 0;               // SweepOptions::standoff, of a sweep at one depth
  // With SweepOptions::depths: those standoffs. terms and settled then hold
  // one block of candidates() per depth (depth d's candidate c at
  // d * candidates() + c), and so does each metric's scores until
  // keep_best_depths leaves every candidate its best depth's score.
  std::vector<double> depths;
  // After keep_best_depths: per metric, per candidate, the index into
  // `depths` of its score. Empty for a sweep at one depth.
  std::vector<std::vector<uint8_t>> best_depth;
  TermsVector terms;                 // voxels.size() * rolls (per depth), candidate c = v*rolls + k
  // cpu without exact_terms: 1 for a candidate settled by the score floor
  // (every selected score +0; its collisions only counted up to the cap,
  // its rays not walked), same indexing; empty when no candidate can be.
  // No such candidate is a best grasp (those score above 0).
  std::vector<uint8_t> settled;
  std::vector<std::vector<double>> scores;  // per selected metric, same indexing
  // Per selected metric, its own terms (gm_metric.term_count per candidate,
  // candidate-major; NaN: not computed); empty for a metric without terms.
  std::vector<std::vector<double>> metric_terms;
  int threads = 1;
  double seconds = 0;                // the whole call, set-up included
  double seconds_setup = 0;          // of which: the reference octree or the fast path's brick index
  double cpu_seconds = 0;            // CPU time of the scoring threads (templates built included), summed
  uint64_t templated = 0;            // candidates whose boxes were counted through a SpanTemplate
  uint64_t templates = 0;            // span templates built (usable)
  bool cancelled = false;
  std::string device;                // cuda: the device that scored
  std::vector<std::string> notes;    // one line each, for stderr (e.g. a CPU-only metric on cuda)
  uint64_t candidates() const { return uint64_t(voxels.size()) * rolls; }
  uint32_t depth_blocks() const { return depths.empty() ? 1u : uint32_t(depths.size()); }
  // The depth whose score metric `m` kept for candidate c, its standoff and
  // its terms (a sweep at one depth: 0, `standoff`, terms[c]).
  uint32_t depth_of(size_t m, uint64_t c) const { return best_depth.empty() ? 0u : best_depth[m][c]; }
  double standoff_of(size_t m, uint64_t c) const { return depths.empty() ? standoff : depths[depth_of(m, c)]; }
  const ProbeTerms& terms_of(size_t m, uint64_t c) const { return terms[depth_of(m, c) * candidates() + c]; }
};

// Scores the R candidates of one voxel with metric m through its plugin:
// "" or the one-line failure (every backend's scoring call), a score
// outside [0, 1] (NaN included) being one; checked_scores' -0.0 rule.
std::string score_voxel(const SelectedMetric& m, const gm_metric_context& ctx, const gm_probes* probes, uint32_t R,
                        double* scores, double* scratch, const Index3& voxel);
// The same for a metric that reads `contacts` (GM_NEEDS_CONTACTS) or writes
// terms (gm_metric.term_count values per candidate into `terms`).
std::string score_voxel(const SelectedMetric& m, const gm_metric_context& ctx, const gm_probes* probes, uint32_t R,
                        double* scores, double* scratch, const Index3& voxel, const gm_contact_geometry* contacts,
                        double* terms);

// The contact geometry of surface `s` and the body of `opt`, without frames
// (each scoring thread points `frames` at its own candidates').
gm_contact_geometry contact_geometry(const Surface& s, const SweepOptions& opt);
// The check of every score a metric gives, whichever computed it: "" when
// scores[0, R) of the candidates at `voxel` all lie in [0, 1], else the one
// line naming the metric, its value, the voxel and the roll; every -0.0
// becomes +0.0 (no output writes "-0").
std::string checked_scores(const SelectedMetric& m, double* scores, uint32_t R, const Index3& voxel);

// Threads a request for `threads` resolves to (0 = all cores).
int resolve_threads(int threads);

// A result for `voxels` x opt.rolls candidates and `metrics` metrics, its
// terms and scores zero, before any backend fills them.
SweepResult sized_sweep_result(const std::vector<uint32_t>& voxels, size_t metrics, const SweepOptions& opt);
// Sizes r.metric_terms for the metrics that declare terms (all NaN).
void size_metric_terms(SweepResult& r, const std::vector<SelectedMetric>& metrics);

// The sweep of opt.backend (backends/backend.hpp), for either layout
// (OccupancyGrid, SparseGrid: identical results).
SweepResult run_sweep(const Grid& g, const Surface& s, const ProbeSetup& setup,
                      const std::vector<SelectedMetric>& metrics, const std::vector<uint32_t>& voxels,
                      const SweepOptions& opt);

// A sweep with SweepOptions::depths: every candidate scored at each depth
// (the backend's sweep once per depth), the blocks one after the other.
SweepResult run_depth_sweep(const Grid& g, const Surface& s, const ProbeSetup& setup,
                            const std::vector<SelectedMetric>& metrics, const std::vector<uint32_t>& voxels,
                            const SweepOptions& opt);

// Per metric and candidate, the best of its depths' scores (the first
// listed depth on ties) and that depth (best_depth); nothing for a sweep at
// one depth. What the maps and best grasps are made of.
void keep_best_depths(SweepResult& r);

// The map value of each scored voxel: max over rolls, lowest roll on ties.
struct MapValues {
  std::vector<double> value;
  std::vector<uint8_t> best_roll;
};
MapValues reduce_map(const std::vector<double>& scores, uint32_t rolls);

// Spec section 7: ordered by score (ties: voxel order, then lower roll),
// greedy non-maximum suppression on candidate origins, the first K positive.
struct Grasp {
  uint64_t candidate = 0;   // v*rolls + k in the sweep
  uint32_t surface_index = 0;
  uint32_t roll = 0;
  double score = 0;
  double standoff = 0;      // the depth its frame was posed at
  Frame frame;
};
// `metric` picks the depth of each candidate after keep_best_depths;
// `standoff` poses a sweep at one depth.
std::vector<Grasp> best_grasps(const SweepResult& r, const std::vector<double>& scores,
                               const Surface& s, double leaf, double standoff, uint32_t top_k,
                               double nms_radius, size_t metric = 0);

}  // namespace graspmap
