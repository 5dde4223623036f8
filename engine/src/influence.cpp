#include "graspmap/influence.hpp"

#include <algorithm>
#include <cmath>
#include <tuple>

#include "graspmap/grid_build.hpp"
#include "graspmap/normals.hpp"
#include "graspmap/pose.hpp"

namespace graspmap {

namespace {

IndexRange grown(IndexRange r, int64_t by) {
  for (int a = 0; a < 3; ++a) r.lo[a] -= by, r.hi[a] += by;
  return r;
}

// Rows (j, k) with their sorted, disjoint runs; the symmetric difference
// of two such lists, row by row.
std::vector<VoxelRun> changed_runs(const std::vector<VoxelRun>& a, const std::vector<VoxelRun>& b) {
  std::vector<VoxelRun> out;
  auto row_less = [](const VoxelRun& x, const VoxelRun& y) { return std::tie(x.k, x.j) < std::tie(y.k, y.j); };
  size_t p = 0, q = 0;
  std::vector<std::pair<int32_t, int>> edges;  // +1 at a run's start, -1 past its end; parity = changed
  while (p < a.size() || q < b.size()) {
    const VoxelRun& row = (q >= b.size() || (p < a.size() && row_less(a[p], b[q]))) ? a[p] : b[q];
    edges.clear();
    for (; p < a.size() && !row_less(row, a[p]) && !row_less(a[p], row); ++p)
      edges.push_back({a[p].i0, 1}), edges.push_back({a[p].i1, 1});
    for (; q < b.size() && !row_less(row, b[q]) && !row_less(b[q], row); ++q)
      edges.push_back({b[q].i0, 1}), edges.push_back({b[q].i1, 1});
    std::sort(edges.begin(), edges.end());
    // Each list's runs are disjoint: a voxel is changed where an odd number
    // of run boundaries lies at or before it.
    int parity = 0;
    for (size_t e = 0; e < edges.size(); ++e) {
      parity ^= 1;
      if (parity && e + 1 < edges.size() && edges[e + 1].first > edges[e].first)
        out.push_back({row.k, row.j, edges[e].first, edges[e + 1].first});
    }
  }
  return out;
}

// How far the region's box grows: the jaw rays cross it and read the
// surface status and normal of every cell they hit.
int64_t region_growth(const ProbeSetup& setup, int normal_radius) {
  return setup.rays() ? int64_t(normal_radius) + 2 : 1;
}

double farthest_corner(const Box& b, double eps) {
  double d = 0;
  for (int c = 0; c < 8; ++c) {
    const Vec3 p{(c & 1) ? b.hi.x + eps : b.lo.x - eps, (c & 2) ? b.hi.y + eps : b.lo.y - eps,
                 (c & 4) ? b.hi.z + eps : b.lo.z - eps};
    d = std::max(d, norm(p));
  }
  return d;
}

}  // namespace

InfluenceSetup::InfluenceSetup(const ProbeSetup& s, std::vector<double> standoffs_m, uint32_t roll_count, int radius,
                               std::optional<std::vector<Box>> body_boxes)
    : setup(&s), standoffs(std::move(standoffs_m)), rolls(roll_count), normal_radius(radius) {
  const BoxSet& b = s.boxes;
  if (body_boxes)
    body = std::move(*body_boxes);
  else
    body.assign(b.body, b.body + b.nbody);
  double far = farthest_corner(b.region, b.eps);
  int64_t growth = region_growth(s, radius);
  for (const Box& x : body) far = std::max(far, farthest_corner(x, b.eps));
  double standoff = 0;
  for (double d : standoffs) standoff = std::max(standoff, std::fabs(d));
  // The posed boxes' index ranges round outwards by at most one voxel.
  reach = int64_t(std::ceil((far + standoff) / s.leaf)) + 1 + std::max<int64_t>(growth, 1);
  reach = std::max<int64_t>(reach, int64_t(radius) + 1);
}

IndexRange influence_bound(const InfluenceSetup& in, const Index3& v) {
  return grown(IndexRange{{v.i, v.j, v.k}, {v.i, v.j, v.k}}, in.reach);
}

IndexRange normal_influence(const Index3& v, int normal_radius) {
  return grown(IndexRange{{v.i, v.j, v.k}, {v.i, v.j, v.k}}, int64_t(normal_radius) + 1);
}

std::vector<IndexRange> candidate_influence(const InfluenceSetup& in, const Index3& v, const Vec3& n) {
  const ProbeSetup& setup = *in.setup;
  const BoxSet& boxes = setup.boxes;
  const double h = setup.leaf;
  std::vector<IndexRange> out;
  out.reserve(1 + in.standoffs.size() * in.rolls * (1 + in.body.size()));
  out.push_back(normal_influence(v, in.normal_radius));
  const int64_t growth = region_growth(setup, in.normal_radius);
  const Vec3 c = voxel_centre(v, h);
  for (double standoff : in.standoffs)
    for (uint32_t k = 0; k < in.rolls; ++k) {
      const Frame f = candidate_frame(c, n, standoff, k, in.rolls);
      out.push_back(grown(box_index_range(boxes.region, f, h, boxes.eps), growth));
      for (const Box& b : in.body) out.push_back(grown(box_index_range(b, f, h, boxes.eps), 1));
    }
  return out;
}

ChangedVoxels::ChangedVoxels(const std::vector<VoxelRun>& before, const std::vector<VoxelRun>& after, double leaf) {
  const std::vector<VoxelRun> runs = changed_runs(before, after);
  if (runs.empty()) return;
  VoxelSet set;
  set.leaf = leaf;
  box_ = IndexRange{{runs[0].i0, runs[0].j, runs[0].k}, {runs[0].i1 - 1, runs[0].j, runs[0].k}};
  for (const VoxelRun& x : runs) {
    const int64_t lo[3] = {x.i0, x.j, x.k}, hi[3] = {int64_t(x.i1) - 1, x.j, x.k};
    for (int a = 0; a < 3; ++a) box_.lo[a] = std::min(box_.lo[a], lo[a]), box_.hi[a] = std::max(box_.hi[a], hi[a]);
    VoxelBox b;
    b.min = {x.i0, x.j, x.k};
    b.size[0] = uint32_t(int64_t(x.i1) - x.i0), b.size[1] = 1, b.size[2] = 1;
    set.boxes.push_back(b);
    count_ += b.size[0];
  }
  grid_ = build_grid(set, 0);
  bricks_ = BrickIndex(grid_);
}

bool ChangedVoxels::touches_inside(const IndexRange& r) const {
  if (!bricks_.any(r.lo[0], r.hi[0], r.lo[1], r.hi[1], r.lo[2], r.hi[2])) return false;
  const GridShape& g = grid_.shape();
  const int64_t j0 = std::max<int64_t>(r.lo[1], g.min.j), j1 = std::min<int64_t>(r.hi[1], g.min.j + g.ny - 1);
  const int64_t k0 = std::max<int64_t>(r.lo[2], g.min.k), k1 = std::min<int64_t>(r.hi[2], g.min.k + g.nz - 1);
  const int64_t i0 = std::max<int64_t>(r.lo[0], g.min.i), i1 = std::min<int64_t>(r.hi[0], g.min.i + g.nx - 1);
  if (i0 > i1) return false;
  for (int64_t k = k0; k <= k1; ++k)
    for (int64_t j = j0; j <= j1; ++j)
      if (grid_.count_span(int32_t(i0), int32_t(i1), int32_t(j), int32_t(k))) return true;
  return false;
}

std::vector<uint8_t> reuse_normals(const NormalReuse& r, Surface& s, int normal_radius) {
  const std::vector<Index3>& old = *r.voxels;
  // Appended rather than sized first: each page is written once.
  s.normals.clear();
  s.normals.reserve(s.voxels.size());
  std::vector<uint8_t> estimate;
  estimate.reserve(s.voxels.size());
  size_t p = 0;
  for (const Index3& x : s.voxels) {
    while (p < old.size() && in_voxel_order(old[p], x)) ++p;
    const bool reuse = p < old.size() && old[p] == x && !r.changed->touches(normal_influence(x, normal_radius));
    s.normals.push_back(reuse ? (*r.normals)[p] : undefined_normal());
    estimate.push_back(!reuse);
  }
  return estimate;
}

std::vector<uint8_t> touched_voxels(const ChangedVoxels& changed, const InfluenceSetup& in, const Surface& s,
                                    const std::vector<uint32_t>& voxels, int threads) {
  std::vector<uint8_t> out(voxels.size(), 0);
  if (!changed.count()) return out;
  const int64_t n = int64_t(voxels.size());
#pragma omp parallel for num_threads(threads > 0 ? threads : 1) schedule(dynamic, 256)
  for (int64_t x = 0; x < n; ++x) {
    const uint32_t si = voxels[size_t(x)];
    if (!changed.touches(influence_bound(in, s.voxels[si]))) continue;
    for (const IndexRange& r : candidate_influence(in, s.voxels[si], s.normals[si]))
      if (changed.touches(r)) {
        out[size_t(x)] = 1;
        break;
      }
  }
  return out;
}

}  // namespace graspmap
