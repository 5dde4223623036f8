// Regions: the 6-connected regions of a voxel mask over all bricks, and the
// two passes over them that follow the classification.
//
// Open regions: a 6-connected region of inside voxels whose mean w is below
// `min_region_winding` is the cavity of a bowl, a dish or an open box (w rises
// above the threshold there too, the sheet or the walls covering more than
// half of what its voxels see), not a solid, and is dropped. A solid with
// cracks or small holes keeps w near 1 but close to the holes. Sums in fixed
// point (2^-20), so that they add up to the same bits in any order.
//
// Enclosed pockets: free voxels the exterior (the free voxels 6-connected to
// the grid's border) cannot reach are solid too: a cavity sealed inside a
// part, or where overlapping parts of opposite orientation cancel w.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <utility>
#include <vector>

#include "graspmap/core/parallel_error.hpp"
#include "voxelize_internal.hpp"

namespace graspmap::io::voxelize_internal {

namespace {

// A mask over the bricks: mask(b, words) says, for brick b, 0 (empty), 1
// (every valid voxel) or 2 (the words it wrote).
struct InsideMask {  // the inside voxels
  const Bricks& g;
  int operator()(uint64_t b, uint64_t* m) const;
};
struct FreeMask {  // the voxels neither shell nor inside
  const Bricks& g;
  int operator()(uint64_t b, uint64_t* m) const;
};

// The regions of a mask. A node is one component of one brick's mask (a full
// brick is one node); nodes of face-adjacent bricks whose voxels touch
// across the face are joined.
struct Regions {
  std::vector<uint64_t> offset;  // first node of each brick (count + 1)
  std::vector<uint32_t> parent;
  uint32_t root(uint64_t node);
  uint64_t nodes(uint64_t b) const { return offset[b + 1] - offset[b]; }
};
template <class Mask>
Regions regions(const Bricks& g, const Mask& mask);

// A thread's scratch for the work on one brick.
struct BrickScratch {
  std::vector<uint64_t> comps, more;  // a brick's components and its neighbour's
  uint64_t m[kWords];
};
// Runs f(b, scratch) for every brick b, in parallel, `chunk` bricks a grab,
// and returns the sum of what it returns. Through a ParallelError
// (parallel_error.hpp): components() allocates.
template <class F>
uint64_t sum_over_bricks(const Bricks& g, int64_t chunk, const F& f);

uint64_t add_region_stats(const Bricks& g, Regions& R, uint64_t b, const Winding& wabs, BrickScratch& x,
                          std::vector<uint64_t>& rcnt, std::vector<uint64_t>& rw);
uint64_t mark_open_in_brick(const Bricks& g, Regions& R, uint64_t b, std::vector<uint8_t>& open, BrickScratch& x);
template <class Mask>
uint64_t move_components(Bricks& g, Regions& R, uint64_t b, const Mask& mask, const std::vector<uint8_t>& flag,
                         uint8_t when, uint32_t to, BrickScratch& x);

}  // namespace

void drop_open_regions(Bricks& g, const Winding& wabs, double min_region_winding, VoxelizeStats& st) {
  Regions R = regions(g, InsideMask{g});
  // Statistics per node, then per region (its root).
  const uint64_t nodes = R.parent.size();
  std::vector<uint64_t> rcnt(size_t(nodes), 0), rw(size_t(nodes), 0);
  sum_over_bricks(g, 1024, [&](uint64_t b, BrickScratch& x) { return add_region_stats(g, R, b, wabs, x, rcnt, rw); });
  std::vector<uint8_t> drop(size_t(nodes), 0);
  for (uint64_t r = 0; r < nodes; ++r) {
    if (R.parent[size_t(r)] != r || rcnt[size_t(r)] == 0) continue;
    if (double(rw[size_t(r)]) < min_region_winding * 1048576.0 * double(rcnt[size_t(r)])) {
      drop[size_t(r)] = 1;
      st.open_regions += 1;
      st.open_voxels += rcnt[size_t(r)];
    }
  }
  sum_over_bricks(g, 1024, [&](uint64_t b, BrickScratch& x) {
    return move_components(g, R, b, InsideMask{g}, drop, 1, kOutside, x);  // the dropped regions out
  });
}

uint64_t fill_enclosed_pockets(Bricks& g) {
  Regions R = regions(g, FreeMask{g});
  const uint64_t nodes = R.parent.size();
  std::vector<uint8_t> open(size_t(nodes), 0);
  sum_over_bricks(g, 1024, [&](uint64_t b, BrickScratch& x) { return mark_open_in_brick(g, R, b, open, x); });
  return sum_over_bricks(g, 1024, [&](uint64_t b, BrickScratch& x) {
    return move_components(g, R, b, FreeMask{g}, open, 0, kInside, x);  // the regions not open in
  });
}

namespace {

int InsideMask::operator()(uint64_t b, uint64_t* m) const {
  const uint32_t s = g.top[size_t(b)];
  if (s == kOutside) return 0;
  if (s == kInside) return 1;
  std::memcpy(m, &g.inside[size_t(s - kFirstSlot) * kWords], kWords * sizeof(uint64_t));
  return 2;
}

int FreeMask::operator()(uint64_t b, uint64_t* m) const {
  const uint32_t s = g.top[size_t(b)];
  if (s == kInside) return 0;
  if (s == kOutside) return 1;
  g.valid(b, m);
  const uint64_t* sh = &g.shell[size_t(s - kFirstSlot) * kWords];
  const uint64_t* in = &g.inside[size_t(s - kFirstSlot) * kWords];
  for (int r = 0; r < kWords; ++r) m[r] &= ~(sh[r] | in[r]);
  return 2;
}

// Lock-free union-find whose root is the smallest index of its set, whatever
// the order of the unions: the regions are a function of the masks alone.
uint32_t uf_find(uint32_t* p, uint32_t x) {
  for (;;) {
    uint32_t px = __atomic_load_n(&p[x], __ATOMIC_ACQUIRE);
    if (px == x) return x;
    uint32_t gp = __atomic_load_n(&p[px], __ATOMIC_ACQUIRE);
    if (gp != px) __atomic_compare_exchange_n(&p[x], &px, gp, false, __ATOMIC_ACQ_REL, __ATOMIC_ACQUIRE);
    x = gp;
  }
}
void uf_unite(uint32_t* p, uint32_t a, uint32_t b) {
  for (;;) {
    a = uf_find(p, a), b = uf_find(p, b);
    if (a == b) return;
    if (a < b) std::swap(a, b);
    uint32_t expect = a;
    if (__atomic_compare_exchange_n(&p[a], &expect, b, false, __ATOMIC_ACQ_REL, __ATOMIC_ACQUIRE)) return;
  }
}

uint32_t Regions::root(uint64_t node) { return uf_find(parent.data(), uint32_t(node)); }

// Whether component A of a brick and component B of its neighbour along
// axis ax (the next brick up that axis) touch across their shared face.
bool touch_across(const uint64_t* A, const uint64_t* B, int ax) {
  bool touch = false;
  for (int q = 0; q < 8 && !touch; ++q)
    for (int s = 0; s < 8 && !touch; ++s) {
      const int r = q * 8 + s;
      if (ax == 0) touch = ((A[r] >> 63) & B[r] & 1u) != 0;
      else if (ax == 1) touch = s == 7 && (A[r] & B[r - 7]) != 0;
      else touch = q == 7 && (A[r] & B[r - 56]) != 0;
    }
  return touch;
}

// Joins the nodes of brick b with those of its three neighbours up the axes.
template <class Mask>
uint64_t join_brick(const Bricks& g, Regions& R, const Mask& mask, uint64_t b, BrickScratch& x) {
  std::vector<uint64_t>& ca = x.comps, &cb = x.more;
  uint64_t* m = x.m;
  uint32_t* P = R.parent.data();
  const uint64_t na = R.nodes(b);
  if (na == 0) return 0;
  const int ka = mask(b, m);
  brick_components(g, b, ka, m, ca);
  int64_t bw, bj, bk;
  g.coords(b, bw, bj, bk);
  for (int ax = 0; ax < 3; ++ax) {
    if ((ax == 0 && bw + 1 >= g.bx) || (ax == 1 && bj + 1 >= g.by) || (ax == 2 && bk + 1 >= g.bz)) continue;
    const uint64_t nb = g.id(bw + (ax == 0), bj + (ax == 1), bk + (ax == 2));
    const uint64_t nn = R.nodes(nb);
    if (nn == 0) continue;
    const int kb = mask(nb, m);
    if (ka == 1 && kb == 1) {
      uf_unite(P, uint32_t(R.offset[b]), uint32_t(R.offset[nb]));
      continue;
    }
    brick_components(g, nb, kb, m, cb);
    for (uint64_t p = 0; p < na; ++p)
      for (uint64_t q = 0; q < nn; ++q)
        if (touch_across(ca.data() + p * kWords, cb.data() + q * kWords, ax))
          uf_unite(P, uint32_t(R.offset[b] + p), uint32_t(R.offset[nb] + q));
  }
  return 0;
}

// Brick b's node count: its mask's components.
template <class Mask>
uint64_t count_nodes(const Mask& mask, uint64_t b, Regions& R, BrickScratch& x) {
  const int kind = mask(b, x.m);
  if (kind == 1) R.offset[size_t(b) + 1] = 1;
  else if (kind == 2) x.comps.clear(), R.offset[size_t(b) + 1] = components(x.m, x.comps);
  return 0;
}

template <class F>
uint64_t sum_over_bricks(const Bricks& g, int64_t chunk, const F& f) {
  uint64_t sum = 0;
  ParallelError pe;
#pragma omp parallel reduction(+ : sum)
  {
    BrickScratch x;
#pragma omp for schedule(dynamic, chunk)
    for (int64_t b = 0; b < int64_t(g.count); ++b) {
      if (pe.skips(b)) continue;
      pe.run(b, [&] { sum += f(uint64_t(b), x); });
    }
  }
  pe.rethrow();
  return sum;
}

template <class Mask>
Regions regions(const Bricks& g, const Mask& mask) {
  Regions R;
  R.offset.assign(size_t(g.count) + 1, 0);
  sum_over_bricks(g, 4096, [&](uint64_t b, BrickScratch& x) { return count_nodes(mask, b, R, x); });
  for (size_t b = 1; b < R.offset.size(); ++b) R.offset[b] += R.offset[b - 1];
  if (R.offset.back() >= (uint64_t(1) << 32) - 1)
    throw std::runtime_error("mesh voxeliser: more than 2^32 regions of bricks");
  R.parent.resize(size_t(R.offset.back()));
  for (size_t i = 0; i < R.parent.size(); ++i) R.parent[i] = uint32_t(i);
  sum_over_bricks(g, 4096, [&](uint64_t b, BrickScratch& x) { return join_brick(g, R, mask, b, x); });
  return R;
}

// Adds each inside component of brick b to its region's voxel count and its
// sum of |w| (at the component's central voxel, capped at 64, in fixed point).
uint64_t add_region_stats(const Bricks& g, Regions& R, uint64_t b, const Winding& wabs, BrickScratch& x,
                          std::vector<uint64_t>& rcnt, std::vector<uint64_t>& rw) {
  std::vector<uint64_t>& comps = x.comps;
  uint64_t* m = x.m;
  const uint64_t nn = R.nodes(b);
  if (nn == 0) return 0;
  const int kind = InsideMask{g}(b, m);
  brick_components(g, b, kind, m, comps);
  for (uint64_t c = 0; c < nn; ++c) {
    const uint64_t* cm = comps.data() + c * kWords;
    int rc, bc;
    central_voxel(cm, rc, bc);
    const uint64_t k = popcount(cm);
    const double w = std::min(wabs(g.centre(b, rc, bc)), 64.0);
    const uint64_t node = R.offset[b] + c;
    const uint32_t root = R.root(node);
    __atomic_fetch_add(&rcnt[root], k, __ATOMIC_RELAXED);
    __atomic_fetch_add(&rw[root], k * uint64_t(std::llround(w * 1048576.0)), __ATOMIC_RELAXED);
  }
  return 0;
}

// Marks open the regions of the free components of brick b, on the grid's
// border, that touch the border.
uint64_t mark_open_in_brick(const Bricks& g, Regions& R, uint64_t b, std::vector<uint8_t>& open, BrickScratch& x) {
  std::vector<uint64_t>& comps = x.comps;
  uint64_t* m = x.m;
  uint64_t bd[kWords];
  const uint64_t nn = R.nodes(b);
  if (nn == 0) return 0;
  int64_t bw, bj, bk;
  g.coords(b, bw, bj, bk);
  if (!(bw == 0 || bj == 0 || bk == 0 || bw == g.bx - 1 || bj == g.by - 1 || bk == g.bz - 1)) return 0;
  g.border(b, bd);
  const int kind = FreeMask{g}(b, m);
  brick_components(g, b, kind, m, comps);
  for (uint64_t c = 0; c < nn; ++c) {
    bool touches = false;
    for (int r = 0; r < kWords && !touches; ++r) touches = (comps[c * kWords + size_t(r)] & bd[r]) != 0;
    if (touches) __atomic_store_n(&open[R.root(R.offset[b] + c)], uint8_t(1), __ATOMIC_RELAXED);
  }
  return 0;
}

// Moves brick b's components of `mask` whose region's flag is `when` to the
// state `to`: into the inside (kInside) or out of it (kOutside). Returns
// their voxels.
template <class Mask>
uint64_t move_components(Bricks& g, Regions& R, uint64_t b, const Mask& mask, const std::vector<uint8_t>& flag,
                         uint8_t when, uint32_t to, BrickScratch& x) {
  std::vector<uint64_t>& comps = x.comps;
  uint64_t* m = x.m;
  const uint64_t nn = R.nodes(b);
  if (nn == 0) return 0;
  uint64_t moved = 0;
  const int kind = mask(b, m);
  if (kind == 1) {
    if (flag[R.root(R.offset[b])] == when) {
      g.valid(b, m);
      moved += popcount(m);
      g.top[size_t(b)] = to;
    }
    return moved;
  }
  comps.clear();
  components(m, comps);
  uint64_t* in = &g.inside[size_t(g.top[size_t(b)] - kFirstSlot) * kWords];
  for (uint64_t c = 0; c < nn; ++c)
    if (flag[R.root(R.offset[b] + c)] == when) {
      const uint64_t* cm = &comps[c * kWords];
      moved += popcount(cm);
      if (to == kInside)
        for (int r = 0; r < kWords; ++r) in[r] |= cm[r];
      else
        for (int r = 0; r < kWords; ++r) in[r] &= ~cm[r];
    }
  return moved;
}

}  // namespace

}  // namespace graspmap::io::voxelize_internal
