// What a candidate's result depends on, for `graspmap update`: the voxels
// whose occupancy can change any term of a surface voxel's rolls or the
// voxel's own surface status and normal, as index boxes; and the voxels
// that changed between two targets, to test those boxes against.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/voxel_runs.hpp"
#include "graspmap/grid.hpp"
#include "graspmap/probes.hpp"

namespace graspmap {

// The pose-independent part of the influence of the candidates of one sweep.
struct InfluenceSetup {
  // `standoffs`: the sweep's one standoff, or every depth of --depths;
  // `body`: the body boxes whose occupancy decides a candidate's result,
  // when more than the setup's are read (the approach corridor's swept
  // boxes, the fragile test's whole body).
  InfluenceSetup(const ProbeSetup& setup, std::vector<double> standoffs, uint32_t rolls, int normal_radius,
                 std::optional<std::vector<Box>> body = std::nullopt);
  const ProbeSetup* setup;
  std::vector<double> standoffs;
  uint32_t rolls;
  int normal_radius;  // effective (normal_radius() of the run's NormalParams)
  std::vector<Box> body;  // the setup's body boxes, or those given
  // Voxels from a candidate's voxel to the farthest voxel of any of its
  // candidate_influence boxes, whatever its normal: the boxes' corners'
  // farthest distance from the gripper origin, the standoff and the growth
  // (what lets most voxels, far from every change, skip the posed boxes).
  int64_t reach = 0;
};

// The cube of normal_radius + 1 voxels around v: the voxels whose
// occupancy decides v's surface status and normal (the surface voxels of
// its ball, each a surface voxel by its 26 neighbours).
IndexRange normal_influence(const Index3& v, int normal_radius);

// Every index box (inclusive, world voxel indices) whose voxels' occupancy
// can change the result of surface voxel v with normal n: the cube of
// normal_radius + 1 around v (its surface status and the surface voxels of
// its normal's ball); per roll, the region grown by normal_radius + 2 when
// rays are walked (the jaw rays cross it and read the surface status and
// normal of every cell they hit), by 1 otherwise; each body box grown by 1.
// The one place that says how far a change reaches: options that extend a
// candidate's probes extend these boxes.
std::vector<IndexRange> candidate_influence(const InfluenceSetup& in, const Index3& v, const Vec3& n);

// The cube of in.reach voxels around v, which holds every box of
// candidate_influence(in, v, n) for any normal n.
IndexRange influence_bound(const InfluenceSetup& in, const Index3& v);

// The voxels occupied in exactly one of two targets.
class ChangedVoxels {
 public:
  ChangedVoxels(const std::vector<VoxelRun>& before, const std::vector<VoxelRun>& after, double leaf);
  uint64_t count() const { return count_; }
  // True when some changed voxel lies in r. Inline up to the changed
  // voxels' bounding box, which most of a surface's boxes miss.
  bool touches(const IndexRange& r) const {
    for (int a = 0; a < 3; ++a)
      if (r.hi[a] < box_.lo[a] || r.lo[a] > box_.hi[a]) return false;
    return count_ && touches_inside(r);
  }

 private:
  bool touches_inside(const IndexRange& r) const;
  uint64_t count_ = 0;
  IndexRange box_{{0, 0, 0}, {-1, -1, -1}};  // the changed voxels' bounding box; empty: none
  OccupancyGrid grid_;  // over the changed voxels' bounding box
  BrickIndex bricks_;
};

// An earlier target's surface normals, lent to a changed one.
struct NormalReuse {
  const ChangedVoxels* changed = nullptr;
  const std::vector<Index3>* voxels = nullptr;  // the earlier surface, ascending (k, j, i)
  const std::vector<Vec3>* normals = nullptr;   // per earlier surface voxel
};

// Sets s.normals: the earlier normal of every surface voxel of s that was
// one before and whose normal_influence meets no changed voxel, the
// undefined normal elsewhere; returns 1 for each voxel still to estimate
// (NormalParams::only).
std::vector<uint8_t> reuse_normals(const NormalReuse& r, Surface& s, int normal_radius);

// Per candidate voxel (surface indices `voxels` of s): 1 when a changed
// voxel lies in one of its candidate_influence boxes (tested only when one
// lies in its influence_bound).
std::vector<uint8_t> touched_voxels(const ChangedVoxels& changed, const InfluenceSetup& in, const Surface& s,
                                    const std::vector<uint32_t>& voxels, int threads);

}  // namespace graspmap
