// The probes of one candidate (spec section 5): region counts, collisions and
// jaw rays. The fast path counts with row spans and popcounts on the dense
// grid; the reference path (backends/reference/reference_probe.hpp) tests
// every voxel centre of the box's bounding box through any occupancy oracle,
// e.g. liboctomap's search. Both share box_contains, walk_segment and the ray
// set-up, so they agree bit for bit.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/grid.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/plugin_abi.h"
#include "graspmap/probe_core.hpp"
#include "graspmap/ray_walk.hpp"
#include "graspmap/score_floor.hpp"
#include "graspmap/span_template.hpp"
#include "graspmap/sparse_grid.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

class SurfaceHash;  // surface_hash.hpp

// Everything about the probes that does not depend on the pose.
struct ProbeSetup {
  double leaf = 0, eps = 0;
  double width = 0, depth = 0, thickness = 0;
  uint32_t needs = 0;       // GM_NEEDS_* union of the selected metrics
  uint32_t ny = 1, nz = 1;  // ray grid on the region's y-z face
  std::vector<double> ray_y, ray_z;  // pair p = b*nz + c: (ray_y[p], ray_z[p])
  uint32_t pairs() const { return ny * nz; }
  uint32_t rays() const { return (needs & (GM_NEEDS_RAYS | GM_NEEDS_NORMALS)) ? 2 * ny * nz : 0; }
  gm_metric_context context() const;
  // The same as plain data for probe_core.hpp (the CPU path and the GPU's).
  BoxSet boxes;  // the region, and the body boxes only when GM_NEEDS_BODY
  // Body boxes worth proving free once per voxel for all its rolls: those
  // whose roll_envelope is at most 3 times their volume (a large box near
  // the roll axis, like robotiq-2f85's base), with that envelope.
  struct Envelope {
    uint32_t body;
    Box box;
  };
  std::vector<Envelope> envelopes;
  RaySet ray_set() const {
    return {leaf, width, pairs(), ray_y.data(), ray_z.data(), (needs & GM_NEEDS_NORMALS) != 0};
  }
};

// Throws (one line, naming the limit and the coarsest leaf that fits) when
// a candidate's probe counts could exceed 32 bits for gripper g at this leaf:
// region_total, collisions and rays are uint32 in plugin ABI 1, and the
// counts are bounded from the boxes before any is counted. make_probe_setup
// checks it; a command checks it before preparing the target.
void check_probe_counts(const Gripper& g, double leaf, uint32_t needs);
// The most voxel centres (lattice points of spacing `leaf`) that box b,
// grown by eps on every side, can hold in any pose.
double max_centres_in_box(const Box& b, double leaf, double eps);

ProbeSetup make_probe_setup(const Gripper& g, double leaf, uint32_t needs);

// The terms a sweep with `setup` computes, as GM_TERM_* bits: the region's
// always (make_probe_setup adds GM_NEEDS_REGION), collisions with
// GM_NEEDS_BODY, and the ray terms when it walks rays (setup.rays() > 0),
// hits_with_normal among them: probe_rays_core looks every hit cell up among
// the surface voxels whether or not the angles are wanted. Every backend
// probes from the same setup, so they all compute this set.
uint32_t computed_terms(const ProbeSetup& setup);

IndexRange box_index_range(const Box& b, const Frame& f, double h, double eps);

// The centres of row (j, k) inside a posed box form one interval [i0, i1],
// searched within [lo, hi]; empty when i0 > i1. Exact: ends are confirmed
// with box_contains' own comparisons.
void row_interval(const Box& b, const Frame& f, double h, double eps, int32_t j, int32_t k,
                  int64_t lo, int64_t hi, int64_t& i0, int64_t& i1);

// A coarse occupancy summary of a grid: one flag per 8x8x8 brick (aligned
// to the grid's minimum corner) and its 3D summed-volume table, so that "does
// this index box hold any occupied voxel?" is 8 lookups. Collisions only
// count occupied voxels, so a body box (or a brick layer of it) whose index
// range meets no occupied brick is skipped without changing any term.
// Memory: about 4 bytes per brick, 1/128 of the dense grid's bits. Over a
// sparse grid the bricks are 64 voxels long in x (kSparseShiftX): one flag
// per sparse brick, so the index costs what the sparse top table does
// (1/128 of the dense bytes) instead of 1/16; y and z stay 8 (kShift), the
// brick layers the probes step through.
class BrickIndex {
 public:
  static constexpr int kShift = 3;  // 8 voxels per brick edge (y, z; x of a dense grid)
  static constexpr int kSparseShiftX = 6;
  BrickIndex() = default;
  template <class G>
  explicit BrickIndex(const G& g);
  // Bytes of the index over `shape` with bricks 2^x_shift voxels long in x.
  static uint64_t bytes_for(const GridShape& shape, int x_shift);
  // True when some voxel of [i0,i1] x [j0,j1] x [k0,k1] (world indices,
  // inclusive) may be occupied: exact "false" means none is.
  bool any(int64_t i0, int64_t i1, int64_t j0, int64_t j1, int64_t k0, int64_t k1) const {
    return view().any(i0, i1, j0, j1, k0, k1);
  }
  uint64_t bytes() const { return sat_.size() * sizeof(uint32_t); }
  bool empty() const { return sat_.empty(); }
  // The index as plain data (probe_core.hpp); `sat` points into this object.
  BrickView view() const {
    BrickView v = v_;
    v.sat = sat_.empty() ? nullptr : sat_.data();
    return v;
  }
  const std::vector<uint32_t>& prefix_counts() const { return sat_; }

 private:
  BrickView v_;                          // extents and shifts (sat unset)
  std::vector<uint32_t> sat_;            // (bx+1)(by+1)(bz+1), inclusive prefix counts
};

// What probe_fast may use beyond the pose; the defaults count every term
// with no shortcut. None of them changes a term.
struct FastProbeOptions {
  FastProbeOptions() = default;
  explicit FastProbeOptions(const BrickIndex* b) : bricks(b) {}
  // The options of a candidate counted through template t at voxel v.
  FastProbeOptions& through(const TemplateRef& t, const Index3& v) {
    tpl = t;
    at = v;
    return *this;
  }
  // Built from the same grid: body boxes that hang in free space are skipped.
  const BrickIndex* bricks = nullptr;
  ProbeStats* stats = nullptr;  // what the probes touched (graspmap bench)
  // The body boxes known to hold no occupied centre in this pose
  // (roll_free_body), left out.
  uint64_t free_body = 0;
  // Active: the collisions are counted only up to the floor's cap and, once
  // they reach it, the rays are not walked (all misses in `rays`); every
  // selected metric's score is the same bits as with all terms.
  const ScoreFloor* floor = nullptr;
  // The pose's SpanTemplate (mapped by its row symmetry), the candidate
  // standing on voxel `at`: the boxes are counted through it (free_body
  // unused).
  TemplateRef tpl;
  Index3 at{};
  // Built from the same surface: the jaw rays' hit cells are looked up in it
  // instead of by binary search (the same indices).
  const SurfaceHash* surface_hash = nullptr;
};

// Fills `out` (and `rays`, 2P entries when rays are needed) for one pose,
// for either layout (OccupancyGrid, SparseGrid: the same terms). Returns
// true for a candidate settled by `opt.floor`, whose collisions are then a
// lower bound and whose rays are not the pose's.
template <class G>
bool probe_fast(const G& g, const Surface& s, const ProbeSetup& setup, const Frame& f, gm_probes& out, gm_ray* rays,
                const FastProbeOptions& opt = {});

// The body boxes (bits of ProbeSetup::envelopes' boxes) that hold no
// occupied centre at any roll of the voxel whose roll-0 frame is f0: one
// box_has_occupied per envelope, shared by the voxel's R rolls.
template <class G>
uint64_t roll_free_body(const G& g, const ProbeSetup& setup, const Frame& f0, const BrickIndex* bricks);

// Shared by both paths: evaluates the jaw rays through `occupied` (`g`
// only for the surface lookup of a hit cell).
template <class G, class Occupied>
void probe_rays(const Surface& s, const G& g, const ProbeSetup& setup,
                const Frame& f, Occupied&& occupied, gm_probes& out, gm_ray* rays);

// ---- implementation of the templates ------------------------------------

// A Surface as plain data (probe_core.hpp).
inline SurfaceView surface_view(const Surface& s) {
  return {s.keys.data(), uint64_t(s.keys.size()), s.normals.data()};
}

template <class G, class Occupied>
void probe_rays(const Surface& s, const G& g, const ProbeSetup& setup,
                const Frame& f, Occupied&& occupied, gm_probes& out, gm_ray* rays) {
  probe_rays_core(surface_view(s), g.shape(), setup.ray_set(), f, occupied, out, rays);
}

}  // namespace graspmap
