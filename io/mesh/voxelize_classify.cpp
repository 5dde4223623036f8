// Classification: inside or outside by the winding number. The bricks the
// surface touches are judged by component of their free voxels (voxel by
// voxel near the threshold); the others in boxes of bricks, each decided as a
// whole where w is clear of the threshold over it.
#include <algorithm>
#include <array>
#include <cmath>
#include <new>
#include <vector>

#include "graspmap/core/parallel_error.hpp"
#include "voxelize_internal.hpp"

namespace graspmap::io::voxelize_internal {

namespace {

// A box of bricks: {w0, j0, k0, w1, j1, k1}, the bricks [w0, w1) x [j0, j1) x [k0, k1).
using BrickBox = std::array<int64_t, 6>;

// Tiles of 2 x 16 x 16 bricks (128 x 128 x 128 voxels): the work items of
// the bricks the surface does not touch.
constexpr int64_t kTile[3] = {2, 16, 16};

void classify_surface_brick(Bricks& g, const Winding& wabs, int64_t s, std::vector<uint64_t>& comps, uint64_t* m,
                            uint64_t& queries, uint64_t& refined);
void judge_near_threshold(const Bricks& g, const Winding& wabs, uint64_t b, const uint64_t* cm, uint64_t* in,
                          uint64_t& queries);
void classify_tile(Bricks& g, const Winding& wabs, int64_t ti, const int64_t tn[3], std::vector<BrickBox>& todo,
                   uint64_t& queries);
// Sets the state of the bricks of B where one query, or nine, decide them
// all; false where B must be halved.
bool decide_box(Bricks& g, const Winding& wabs, const BrickBox& B, uint64_t& queries);
void halve(const Bricks& g, const BrickBox& B, std::vector<BrickBox>& todo);
// The voxel range of B, clipped to the grid, in cell units.
void box_voxels(const Bricks& g, const BrickBox& B, double lo[3], double hi[3]);

}  // namespace

void classify(Bricks& g, const Winding& wabs, VoxelizeStats& st) {
  g.inside.assign(g.shell.size(), 0);
  uint64_t queries = 0, refined = 0;
  const int64_t tn[3] = {(g.bx + kTile[0] - 1) / kTile[0], (g.by + kTile[1] - 1) / kTile[1],
                         (g.bz + kTile[2] - 1) / kTile[2]};
  const int64_t tiles = tn[0] * tn[1] * tn[2];
  // Surface brick s is work item s, tile ti item slots + ti (parallel_error.hpp).
  const int64_t slots = int64_t(g.slot_brick.size());
  ParallelError pe_classify;
#pragma omp parallel reduction(+ : queries, refined)
  {
    std::vector<uint64_t> comps;
    uint64_t m[kWords];
#pragma omp for schedule(dynamic, 16)
    for (int64_t s = 0; s < slots; ++s) {
      if (pe_classify.skips(s)) continue;
      pe_classify.run(s, [&] { classify_surface_brick(g, wabs, s, comps, m, queries, refined); });
    }
    std::vector<BrickBox> todo;
#pragma omp for schedule(dynamic, 1)
    for (int64_t ti = 0; ti < tiles; ++ti) {
      if (pe_classify.skips(slots + ti)) continue;
      pe_classify.run(slots + ti, [&] { classify_tile(g, wabs, ti, tn, todo, queries); });
    }
  }
  pe_classify.rethrow();
  st.winding_queries = queries;
  st.refined_components = refined;
}

namespace {

// Each 6-connected component of the brick's free voxels (within the brick)
// is judged by the winding number; on a closed surface w is the same over the
// component (no triangle meets the segment between two face-adjacent free
// centres). A component whose w lies within `band` of the threshold (near a
// hole, an open sheet) is judged voxel by voxel.
void classify_surface_brick(Bricks& g, const Winding& wabs, int64_t s, std::vector<uint64_t>& comps, uint64_t* m,
                            uint64_t& queries, uint64_t& refined) {
  if (s == 0 && test_fault("mesh-classify")) throw std::bad_alloc();
  const double thr = wabs.threshold, band = wabs.band;
  const uint64_t b = g.slot_brick[size_t(s)];
  g.valid(b, m);
  const uint64_t* sh = &g.shell[size_t(s) * kWords];
  for (int r = 0; r < kWords; ++r) m[r] &= ~sh[r];
  comps.clear();
  const size_t nc = components(m, comps);
  uint64_t* in = &g.inside[size_t(s) * kWords];
  for (size_t c = 0; c < nc; ++c) {
    const uint64_t* cm = comps.data() + c * kWords;
    // Three samples: the central voxel and both ends. On a closed
    // surface they agree; where the component reaches through a hole
    // (inside and outside joined) or lies near an open sheet they
    // differ or sit near the threshold, and every voxel is judged.
    int rc, bc, r0, b0, r1, b1;
    central_voxel(cm, rc, bc);
    end_voxels(cm, r0, b0, r1, b1);
    const double w = wabs(g.centre(b, rc, bc));
    const double wa = wabs(g.centre(b, r0, b0)), wb = wabs(g.centre(b, r1, b1));
    queries += 3;
    const double wmin = std::min(w, std::min(wa, wb)), wmax = std::max(w, std::max(wa, wb));
    if (wmin >= thr + band || wmax <= thr - band) {
      if (w > thr)
        for (int r = 0; r < kWords; ++r) in[r] |= cm[r];
      continue;
    }
    ++refined;
    judge_near_threshold(g, wabs, b, cm, in, queries);
  }
}

// A component near the threshold, voxel by voxel only near the level set: w
// is sampled on a lattice of every 4th voxel (x 0, 4, .., 60, 63; y and z 0,
// 4, 7) where the component has a voxel; a lattice cell whose samples in the
// component agree, clear of the threshold by kCell, takes their side; the
// voxels of any other cell are judged one by one.
void judge_near_threshold(const Bricks& g, const Winding& wabs, uint64_t b, const uint64_t* cm, uint64_t* in,
                          uint64_t& queries) {
  const double thr = wabs.threshold;
  constexpr double kCell = 0.05;
  static constexpr int xs[17] = {0, 4, 8, 12, 16, 20, 24, 28, 32, 36, 40, 44, 48, 52, 56, 60, 63};
  static constexpr int ys[3] = {0, 4, 7};
  double wv[17][3][3];
  for (int a = 0; a < 17; ++a)
    for (int yb = 0; yb < 3; ++yb)
      for (int zc = 0; zc < 3; ++zc) {
        const int r = ys[zc] * 8 + ys[yb];
        wv[a][yb][zc] = NAN;
        if ((cm[r] >> xs[a]) & 1u) wv[a][yb][zc] = wabs(g.centre(b, r, xs[a])), ++queries;
      }
  for (int ca = 0; ca < 16; ++ca)
    for (int cb = 0; cb < 2; ++cb)
      for (int cc = 0; cc < 2; ++cc) {
        int side = -1;
        bool judge_each = false;
        for (int k = 0; k < 8; ++k) {
          const double v = wv[ca + (k & 1)][cb + ((k >> 1) & 1)][cc + (k >> 2)];
          if (std::isnan(v)) continue;
          const int sd = v > thr;
          if (std::fabs(v - thr) < kCell || (side >= 0 && sd != side)) judge_each = true;
          side = sd;
        }
        judge_each |= side < 0;
        const int x0 = xs[ca], x1 = ca == 15 ? 64 : xs[ca + 1];
        const uint64_t xm = (x1 == 64 ? ~uint64_t(0) : (uint64_t(1) << x1) - 1) & ~((uint64_t(1) << x0) - 1);
        for (int y = ys[cb]; y < (cb ? 8 : 4); ++y)
          for (int z = ys[cc]; z < (cc ? 8 : 4); ++z) {
            const int r = z * 8 + y;
            const uint64_t bits = cm[r] & xm;
            if (!bits) continue;
            if (!judge_each) {
              if (side) in[r] |= bits;
              continue;
            }
            for (uint64_t x = bits; x; x &= x - 1) {
              const int bit = __builtin_ctzll(x);
              ++queries;
              if (wabs(g.centre(b, r, bit)) > thr) in[r] |= uint64_t(1) << bit;
            }
          }
      }
}

// The bricks the surface does not touch, in boxes of bricks: w is harmonic
// there. A box whose eight corners and centre agree (within kAgree) and lie
// clear of the threshold (by kClear) is decided as a whole; any other is
// halved along its longest side, down to single bricks, each decided by the
// query at its centre (on a closed surface w is the same over the whole
// brick). Far from the surface one query decides thousands of bricks.
void classify_tile(Bricks& g, const Winding& wabs, int64_t ti, const int64_t tn[3], std::vector<BrickBox>& todo,
                   uint64_t& queries) {
  const int64_t* tile = kTile;
  const int64_t tw = ti % tn[0], tj = (ti / tn[0]) % tn[1], tk = ti / (tn[0] * tn[1]);
  todo.clear();
  todo.push_back({tw * tile[0], tj * tile[1], tk * tile[2], std::min(g.bx, (tw + 1) * tile[0]),
                  std::min(g.by, (tj + 1) * tile[1]), std::min(g.bz, (tk + 1) * tile[2])});
  while (!todo.empty()) {
    const auto B = todo.back();
    todo.pop_back();
    if (!decide_box(g, wabs, B, queries)) halve(g, B, todo);
  }
}

bool decide_box(Bricks& g, const Winding& wabs, const BrickBox& B, uint64_t& queries) {
  constexpr double kAgree = 0.1, kClear = 0.25;
  const double thr = wabs.threshold;
  double lo[3], hi[3];
  box_voxels(g, B, lo, hi);
  const Vec3 mid{0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  if ((B[3] - B[0]) * (B[4] - B[1]) * (B[5] - B[2]) == 1) {
    uint32_t& st1 = g.top[size_t(g.id(B[0], B[1], B[2]))];
    if (st1 != kOutside) return true;  // a surface brick
    ++queries;
    if (wabs(mid) > thr) st1 = kInside;
    return true;
  }
  bool surface = false;
  for (int64_t bk = B[2]; bk < B[5] && !surface; ++bk)
    for (int64_t bj = B[1]; bj < B[4] && !surface; ++bj)
      for (int64_t bw = B[0]; bw < B[3] && !surface; ++bw) surface = g.top[size_t(g.id(bw, bj, bk))] >= kFirstSlot;
  if (surface) return false;
  double wmin = wabs(mid), wmax = wmin;
  for (int c = 0; c < 8; ++c) {
    const double w = wabs({c & 1 ? hi[0] : lo[0], c & 2 ? hi[1] : lo[1], c & 4 ? hi[2] : lo[2]});
    wmin = std::min(wmin, w), wmax = std::max(wmax, w);
  }
  queries += 9;
  if (!(wmax - wmin < kAgree && (wmin > thr + kClear || wmax < thr - kClear))) return false;
  const uint32_t v = wmin > thr ? kInside : kOutside;
  for (int64_t bk = B[2]; bk < B[5]; ++bk)
    for (int64_t bj = B[1]; bj < B[4]; ++bj)
      for (int64_t bw = B[0]; bw < B[3]; ++bw) g.top[size_t(g.id(bw, bj, bk))] = v;
  return true;
}

// Halves the longest side (in voxels) that spans more than one brick; the
// lower half is taken first.
void halve(const Bricks& g, const BrickBox& B, std::vector<BrickBox>& todo) {
  double lo[3], hi[3];
  box_voxels(g, B, lo, hi);
  int ax = -1;
  double best = 0;
  const int64_t nb[3] = {B[3] - B[0], B[4] - B[1], B[5] - B[2]};
  const double ext[3] = {hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]};
  for (int a2 = 0; a2 < 3; ++a2)
    if (nb[a2] > 1 && ext[a2] > best) best = ext[a2], ax = a2;
  BrickBox low = B, high = B;
  const int64_t mid = B[size_t(ax)] + nb[ax] / 2;
  low[size_t(ax) + 3] = mid, high[size_t(ax)] = mid;
  todo.push_back(high);
  todo.push_back(low);
}

void box_voxels(const Bricks& g, const BrickBox& B, double lo[3], double hi[3]) {
  lo[0] = double(B[0] * 64), hi[0] = double(std::min(B[3] * 64, g.n[0]));
  lo[1] = double(B[1] * 8), hi[1] = double(std::min(B[4] * 8, g.n[1]));
  lo[2] = double(B[2] * 8), hi[2] = double(std::min(B[5] * 8, g.n[2]));
}

}  // namespace

}  // namespace graspmap::io::voxelize_internal
