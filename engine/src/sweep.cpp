#include "graspmap/sweep.hpp"

// What every backend's sweep shares: the result's arrays, the check of
// every score, the map's reduction and the best grasps.
#include <omp.h>

#include <algorithm>
#include <cstdio>
#include <limits>
#include <string>

#include "graspmap/pose.hpp"

namespace graspmap {

namespace {
// Capacity for n elements of a fresh vector, its pages first touched by
// `threads` threads: on a virtual machine a page fault costs about 10 us
// (here), and a map's arrays take thousands of them, which one thread
// would take in turn. Huge pages are asked for first (fewer faults where
// the kernel grants them).
template <class T, class A>
void reserve_touched(std::vector<T, A>& v, size_t n, int threads) {
  v.reserve(n);
  huge_pages::advise(v.data(), n * sizeof(T));
  char* p = reinterpret_cast<char*>(v.data());
  const int64_t pages = int64_t((n * sizeof(T) + 4095) / 4096);
#pragma omp parallel for num_threads(threads) schedule(static)
  for (int64_t q = 0; q < pages; ++q) p[q * 4096] = 0;
}
}  // namespace

int resolve_threads(int threads) { return threads > 0 ? threads : omp_get_num_procs(); }

SweepResult sized_sweep_result(const std::vector<uint32_t>& voxels, size_t metrics, const SweepOptions& opt) {
  SweepResult r;
  r.voxels = voxels;
  r.rolls = opt.rolls;
  r.standoff = opt.standoff;
  r.threads = resolve_threads(opt.threads);
  const uint64_t c = uint64_t(voxels.size()) * opt.rolls;
  reserve_touched(r.terms, c, r.threads);
  r.terms.assign(c, ProbeTerms{});
  r.scores.resize(metrics);
  for (auto& v : r.scores) {
    reserve_touched(v, c, r.threads);
    v.assign(c, 0.0);
  }
  r.metric_terms.resize(metrics);
  return r;
}

void size_metric_terms(SweepResult& r, const std::vector<SelectedMetric>& metrics) {
  for (size_t m = 0; m < metrics.size() && m < r.metric_terms.size(); ++m)
    if (const uint32_t n = metrics[m].api->term_count)
      r.metric_terms[m].assign(r.candidates() * n, std::numeric_limits<double>::quiet_NaN());
}

std::string checked_scores(const SelectedMetric& m, double* scores, uint32_t R, const Index3& voxel) {
  for (uint32_t k = 0; k < R; ++k) {
    // NaN fails both comparisons: no NaN, and nothing outside [0, 1], may
    // reach the map's max or the best grasps' sort (whose order a NaN
    // leaves undefined).
    if (!(scores[k] >= 0.0 && scores[k] <= 1.0)) {
      char v[32];
      std::snprintf(v, sizeof v, "%.17g", scores[k]);
      return "metric '" + m.name + "' returned " + v + " for candidate voxel (" + std::to_string(voxel.i) + ", " +
             std::to_string(voxel.j) + ", " + std::to_string(voxel.k) + ") roll " + std::to_string(k) + " of " +
             std::to_string(R) + "; scores must lie in [0, 1]: fix or remove the plugin " +
             (m.plugin ? m.plugin->path : m.name);
    }
    // -0.0 (M4: a negative ray sum times a collision factor of 0) as +0.0,
    // so that no output writes "-0"; every other value is unchanged.
    scores[k] += 0.0;
  }
  return {};
}

std::string score_voxel(const SelectedMetric& m, const gm_metric_context& ctx, const gm_probes* probes, uint32_t R,
                        double* scores, double* scratch, const Index3& voxel) {
  return score_voxel(m, ctx, probes, R, scores, scratch, voxel, nullptr, nullptr);
}

gm_contact_geometry contact_geometry(const Surface& s, const SweepOptions& opt) {
  static_assert(sizeof(Index3) == 3 * sizeof(int32_t) && sizeof(Vec3) == 3 * sizeof(double),
                "surface voxels and normals travel as plain arrays");
  gm_contact_geometry g{};
  g.struct_size = sizeof g;
  g.surface_voxels = s.voxels.empty() ? nullptr : &s.voxels[0].i;
  g.surface_normals = s.normals.empty() ? nullptr : &s.normals[0].x;
  g.surface_count = s.voxels.size();
  g.centre_of_mass[0] = opt.centre_of_mass.x;
  g.centre_of_mass[1] = opt.centre_of_mass.y;
  g.centre_of_mass[2] = opt.centre_of_mass.z;
  g.radius_of_gyration = opt.radius_of_gyration;
  return g;
}

std::string score_voxel(const SelectedMetric& m, const gm_metric_context& ctx, const gm_probes* probes, uint32_t R,
                        double* scores, double* scratch, const Index3& voxel, const gm_contact_geometry* contacts,
                        double* terms) {
  char err[512];
  err[0] = 0;
  const gm_score_args args{sizeof(gm_score_args), m.values.data(), &ctx, probes, R, scores, scratch, err, sizeof err,
                           contacts, terms};
  if (m.plugin->score(args) == GM_OK)
    return checked_scores(m, scores, R, voxel);
  return "metric '" + m.name + "' failed: " + (err[0] ? err : "no message");
}

MapValues reduce_map(const std::vector<double>& scores, uint32_t R) {
  MapValues m;
  const size_t n = R ? scores.size() / R : 0;
  m.value.resize(n);
  m.best_roll.resize(n);
  for (size_t v = 0; v < n; ++v) {
    uint32_t best = 0;
    for (uint32_t k = 1; k < R; ++k)
      if (scores[v * R + k] > scores[v * R + best]) best = k;
    m.value[v] = scores[v * R + best];
    m.best_roll[v] = uint8_t(best);
  }
  return m;
}

std::vector<Grasp> best_grasps(const SweepResult& r, const std::vector<double>& scores,
                               const Surface& s, double h, double standoff, uint32_t top_k,
                               double nms_radius, size_t metric) {
  std::vector<uint64_t> order;
  for (uint64_t c = 0; c < scores.size(); ++c)
    if (scores[c] > 0) order.push_back(c);
  // Candidate index order is voxel order, then roll: the spec's tie-breaks.
  // A total order (score, then index) with std::sort: the same result as a
  // stable sort, without its temporary buffer (which GCC 12's libstdc++
  // frees in a way ASan reports as an alloc-dealloc mismatch).
  std::sort(order.begin(), order.end(),
            [&](uint64_t a, uint64_t b) { return scores[a] > scores[b] || (scores[a] == scores[b] && a < b); });
  const double radius = nms_radius + 1e-6 * h;
  std::vector<Grasp> kept;
  for (uint64_t c : order) {
    if (kept.size() >= top_k) break;
    Grasp gsp;
    gsp.candidate = c;
    gsp.surface_index = r.voxels[c / r.rolls];
    gsp.roll = uint32_t(c % r.rolls);
    gsp.score = scores[c];
    gsp.standoff = r.best_depth.empty() ? standoff : r.standoff_of(metric, c);
    gsp.frame = candidate_frame(voxel_centre(s.voxels[gsp.surface_index], h),
                                s.normals[gsp.surface_index], gsp.standoff, gsp.roll, r.rolls);
    bool near = false;
    for (const Grasp& k : kept)
      if (norm(gsp.frame.o - k.frame.o) <= radius) {
        near = true;
        break;
      }
    if (!near) kept.push_back(gsp);
  }
  return kept;
}

}  // namespace graspmap
