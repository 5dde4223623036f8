// The shell: the bricks the surface touches, then every cell a triangle
// overlaps (the exact separating-axis test), with the cell's material where
// labels are asked for.
#include <omp.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>

#include "graspmap/core/parallel_error.hpp"
#include "voxelize_internal.hpp"

namespace graspmap::io {

bool triangle_box_overlap(const Vec3& c, const Vec3& e, const Vec3& a, const Vec3& b, const Vec3& cc) {
  const Vec3 v[3] = {a - c, b - c, cc - c};
  const Vec3 f[3] = {v[1] - v[0], v[2] - v[1], v[0] - v[2]};
  // The three box axes.
  for (int ax = 0; ax < 3; ++ax) {
    double mn = std::min(v[0][ax], std::min(v[1][ax], v[2][ax]));
    double mx = std::max(v[0][ax], std::max(v[1][ax], v[2][ax]));
    if (mn > e[ax] || mx < -e[ax]) return false;
  }
  // The triangle's plane.
  Vec3 n = cross(f[0], f[1]);
  double r = e.x * std::fabs(n.x) + e.y * std::fabs(n.y) + e.z * std::fabs(n.z);
  if (std::fabs(dot(n, v[0])) > r) return false;
  // The nine edge x axis directions.
  const Vec3 unit[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      Vec3 d = cross(unit[i], f[j]);
      double p0 = dot(d, v[0]), p1 = dot(d, v[1]), p2 = dot(d, v[2]);
      double rr = e.x * std::fabs(d.x) + e.y * std::fabs(d.y) + e.z * std::fabs(d.z);
      if (std::min(p0, std::min(p1, p2)) > rr || std::max(p0, std::max(p1, p2)) < -rr) return false;
    }
  return true;
}

namespace voxelize_internal {

namespace {

// Marks the bricks triangle t may touch: a closed box test per brick, widened
// by 1/100 voxel so that every cell the exact test of the shell accepts has
// its brick.
void mark_bricks_of(const CellMesh& cm, Bricks& g, uint32_t t) {
  const auto& tr = cm.mesh.triangles[t];
  const Vec3 a = cm.u[tr[0]], b = cm.u[tr[1]], c = cm.u[tr[2]];
  const int64_t* L = cm.L;
  int64_t b0[3], b1[3];
  const int sh[3] = {6, 3, 3};
  for (int ax = 0; ax < 3; ++ax) {
    const double mn = std::min(a[ax], std::min(b[ax], c[ax])), mx = std::max(a[ax], std::max(b[ax], c[ax]));
    b0[ax] = std::max<int64_t>(0, int64_t(std::floor(mn - 0.01)) - L[ax]) >> sh[ax];
    b1[ax] = std::min<int64_t>(g.n[ax] - 1, int64_t(std::floor(mx + 0.01)) - L[ax]) >> sh[ax];
  }
  const Vec3 half{32.01, 4.01, 4.01};
  for (int64_t bk = b0[2]; bk <= b1[2]; ++bk)
    for (int64_t bj = b0[1]; bj <= b1[1]; ++bj)
      for (int64_t bw = b0[0]; bw <= b1[0]; ++bw) {
        uint32_t* s = &g.top[size_t(g.id(bw, bj, bk))];
        if (__atomic_load_n(s, __ATOMIC_RELAXED) != kOutside) continue;
        const Vec3 ctr{double(L[0] + bw * 64 + 32), double(L[1] + bj * 8 + 4), double(L[2] + bk * 8 + 4)};
        if (triangle_box_overlap(ctr, half, a, b, c)) __atomic_store_n(s, kFirstSlot, __ATOMIC_RELAXED);
      }
}

// Sets the shell bits of the cells triangle t overlaps: for each of its
// cells across the two axes other than its normal's largest, the cells of
// the third that its plane crosses, each confirmed by the exact test. A cell
// outside the marked bricks sets `missed`.
void rasterise_triangle(const CellMesh& cm, Bricks& g, uint32_t t, std::vector<std::pair<uint64_t, uint32_t>>* mine,
                        std::atomic<bool>& missed) {
  const auto& tr = cm.mesh.triangles[t];
  const Vec3 a = cm.u[tr[0]], b = cm.u[tr[1]], c = cm.u[tr[2]];
  const int64_t* L = cm.L;
  const Vec3 n = cross(b - a, c - a);
  int dc = 0;
  if (std::fabs(n.y) > std::fabs(n[dc])) dc = 1;
  if (std::fabs(n.z) > std::fabs(n[dc])) dc = 2;
  const int dp = (dc + 1) % 3, dq = (dc + 2) % 3;
  double tmn[3], tmx[3];
  int64_t c0[3], c1[3];
  for (int ax = 0; ax < 3; ++ax) {
    tmn[ax] = std::min(a[ax], std::min(b[ax], c[ax]));
    tmx[ax] = std::max(a[ax], std::max(b[ax], c[ax]));
    c0[ax] = int64_t(std::floor(tmn[ax]));
    c1[ax] = int64_t(std::floor(tmx[ax]));
  }
  const double d = dot(n, a);
  const Vec3 half{0.5, 0.5, 0.5};
  for (int64_t ip = c0[dp]; ip <= c1[dp]; ++ip) {
    double p_lo = std::max(double(ip), tmn[dp]), p_hi = std::min(double(ip + 1), tmx[dp]);
    for (int64_t iq = c0[dq]; iq <= c1[dq]; ++iq) {
      double q_lo = std::max(double(iq), tmn[dq]), q_hi = std::min(double(iq + 1), tmx[dq]);
      double cmin = INFINITY, cmax = -INFINITY;
      for (double pp : {p_lo, p_hi})
        for (double qq : {q_lo, q_hi}) {
          double cv = (d - n[dp] * pp - n[dq] * qq) / n[dc];
          cmin = std::min(cmin, cv), cmax = std::max(cmax, cv);
        }
      int64_t k0 = std::max(c0[dc], int64_t(std::floor(cmin - 1e-9))),
              k1 = std::min(c1[dc], int64_t(std::floor(cmax + 1e-9)));
      for (int64_t ic = k0; ic <= k1; ++ic) {
        int64_t idx[3];
        idx[dp] = ip, idx[dq] = iq, idx[dc] = ic;
        Vec3 centre{double(idx[0]) + 0.5, double(idx[1]) + 0.5, double(idx[2]) + 0.5};
        if (!triangle_box_overlap(centre, half, a, b, c)) continue;
        const int64_t li = idx[0] - L[0], lj = idx[1] - L[1], lk = idx[2] - L[2];
        const uint32_t s = g.top[size_t(g.id(li >> 6, lj >> 3, lk >> 3))];
        if (s < kFirstSlot) {
          missed = true;
          continue;
        }
        uint64_t* word = &g.shell[size_t(s - kFirstSlot) * kWords + size_t((lk & 7) * 8 + (lj & 7))];
        __atomic_fetch_or(word, uint64_t(1) << (li & 63), __ATOMIC_RELAXED);
        if (mine)
          mine->push_back({(uint64_t(lk) * uint64_t(g.n[1]) + uint64_t(lj)) * uint64_t(g.n[0]) + uint64_t(li),
                           cm.mesh.material.empty() ? 0u : cm.mesh.material[t]});
      }
    }
  }
}

}  // namespace

uint64_t mark_surface_bricks(const CellMesh& cm, Bricks& g) {
  // Not wrapped in a ParallelError: arithmetic and atomics on memory
  // allocated before, nothing in the loop throws.
#pragma omp parallel for schedule(dynamic, 256)
  for (int64_t gi = 0; gi < int64_t(cm.good.size()); ++gi) mark_bricks_of(cm, g, cm.good[size_t(gi)]);
  for (uint64_t b = 0; b < g.count; ++b)
    if (g.top[size_t(b)] != kOutside) g.top[size_t(b)] = kFirstSlot + uint32_t(g.slot_brick.size()), g.slot_brick.push_back(b);
  return g.slot_brick.size();
}

uint64_t rasterise_shell(const CellMesh& cm, Bricks& g, ShellLabels& labels, const std::string& what) {
  std::atomic<bool> missed{false};
  ParallelError pe_shell;  // the labels' push_back allocates
#pragma omp parallel for schedule(dynamic, 256)
  for (int64_t gi = 0; gi < int64_t(cm.good.size()); ++gi) {
    if (pe_shell.skips(gi)) continue;
    pe_shell.run(gi, [&] {
      auto* mine = labels.empty() ? nullptr : &labels[size_t(omp_get_thread_num())];
      rasterise_triangle(cm, g, cm.good[size_t(gi)], mine, missed);
    });
  }
  pe_shell.rethrow();
  if (missed) throw std::logic_error(what + ": a shell voxel fell outside the bricks found for its triangle");
  uint64_t shell = 0;
  for (uint64_t wd : g.shell) shell += uint64_t(__builtin_popcountll(wd));
  return shell;
}

}  // namespace voxelize_internal

}  // namespace graspmap::io
