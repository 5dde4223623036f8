// The mesh voxeliser: exact shell by triangle-box overlap, then inside/outside
// by the generalised winding number, brick by brick. See graspmap/io/mesh.hpp
// for the rule and docs/readers.md for the memory model.
//
// Work happens in cell units u = x / h (double), so floor(u) is the spec's
// cell of a point. The mesh's cell range is cut into bricks of 64 (x) x 8 (y)
// x 8 (z) voxels, the sparse grid's: one brick row is one 64-bit word, word
// (dk % 8) * 8 + (dj % 8) of its brick. Only the bricks the surface touches
// hold bits (a shell mask and an inside mask, 1 KiB); every other brick is one
// state in a table of 4 bytes per brick, inside or outside as a whole, so the
// memory follows the surface, not the bounding box.
#include <embree3/rtcore.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <new>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "graspmap/core/memory_budget.hpp"
#include "graspmap/io/mesh.hpp"
#include "graspmap/io/winding.hpp"
#include "graspmap/core/parallel_error.hpp"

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

namespace {

constexpr uint32_t kOutside = 0, kInside = 1, kFirstSlot = 2;  // brick states; >= 2: slot + 2
constexpr int kWords = 64;                                       // words (rows) of a brick

// The bricks of the mesh's cell range.
struct Bricks {
  int64_t n[3] = {0, 0, 0};
  int64_t bx = 0, by = 0, bz = 0;
  uint64_t count = 0;
  std::vector<uint32_t> top;            // per brick: kOutside, kInside or slot + kFirstSlot
  std::vector<uint64_t> shell, inside;  // 64 words per slot
  std::vector<uint64_t> slot_brick;     // the brick of each slot

  void coords(uint64_t b, int64_t& bw, int64_t& bj, int64_t& bk) const {
    bw = int64_t(b % uint64_t(bx));
    bj = int64_t((b / uint64_t(bx)) % uint64_t(by));
    bk = int64_t(b / uint64_t(bx * by));
  }
  uint64_t id(int64_t bw, int64_t bj, int64_t bk) const { return uint64_t((bk * by + bj) * bx + bw); }
  // The voxels of brick b that lie inside the grid.
  void valid(uint64_t b, uint64_t* out) const {
    int64_t bw, bj, bk;
    coords(b, bw, bj, bk);
    const uint64_t xm = (bw == bx - 1 && (n[0] & 63)) ? (uint64_t(1) << (n[0] & 63)) - 1 : ~uint64_t(0);
    for (int r = 0; r < kWords; ++r) {
      const int64_t j = bj * 8 + (r & 7), k = bk * 8 + (r >> 3);
      out[r] = (j < n[1] && k < n[2]) ? xm : 0;
    }
  }
  // Voxels of brick b on the grid's border (what the exterior starts from).
  void border(uint64_t b, uint64_t* out) const {
    int64_t bw, bj, bk;
    coords(b, bw, bj, bk);
    valid(b, out);
    uint64_t xb = 0;
    if (bw == 0) xb |= 1;
    if (bw == (n[0] - 1) >> 6) xb |= uint64_t(1) << ((n[0] - 1) & 63);
    for (int r = 0; r < kWords; ++r) {
      const int64_t j = bj * 8 + (r & 7), k = bk * 8 + (r >> 3);
      if (!(j == 0 || k == 0 || j == n[1] - 1 || k == n[2] - 1)) out[r] &= xb;
    }
  }
  // Centre of voxel bit `bit` of word r of brick b, in cell units from the grid's low corner.
  Vec3 centre(uint64_t b, int r, int bit) const {
    int64_t bw, bj, bk;
    coords(b, bw, bj, bk);
    return {double(bw * 64 + bit) + 0.5, double(bj * 8 + (r & 7)) + 0.5, double(bk * 8 + (r >> 3)) + 0.5};
  }
};

uint64_t rev64(uint64_t x) {
  x = __builtin_bswap64(x);
  x = ((x >> 4) & 0x0F0F0F0F0F0F0F0FULL) | ((x & 0x0F0F0F0F0F0F0F0FULL) << 4);
  x = ((x >> 2) & 0x3333333333333333ULL) | ((x & 0x3333333333333333ULL) << 2);
  return ((x >> 1) & 0x5555555555555555ULL) | ((x & 0x5555555555555555ULL) << 1);
}

// The runs of set bits of m that hold a bit of s (s a subset of m): adding s
// to m carries through each run from its seed upwards; the same on the
// reversed word goes downwards.
uint64_t runs_hit(uint64_t m, uint64_t s) {
  if (!s) return 0;
  const uint64_t up = (((m + s) ^ m) & m) | s;
  const uint64_t rm = rev64(m), rs = rev64(s);
  return up | rev64((((rm + rs) ^ rm) & rm) | rs);
}

// Splits the 64-word mask m into its 6-connected components (within the
// brick), in the order of their first voxel (word, then bit); appends each
// as 64 words to `out` and returns how many.
size_t components(const uint64_t* m, std::vector<uint64_t>& out) {
  uint64_t rest[kWords], cur[kWords];
  std::memcpy(rest, m, sizeof rest);
  size_t c = 0;
  for (int r0 = 0; r0 < kWords; ++r0)
    while (rest[r0]) {
      std::memset(cur, 0, sizeof cur);
      cur[r0] = runs_hit(rest[r0], rest[r0] & (~rest[r0] + 1));
      for (bool changed = true; changed;) {
        changed = false;
        for (int pass = 0; pass < 2; ++pass)
          for (int q = 0; q < kWords; ++q) {
            const int r = pass ? kWords - 1 - q : q;
            if (!rest[r]) continue;
            const int dj = r & 7, dk = r >> 3;
            uint64_t nb = cur[r];
            if (dj > 0) nb |= cur[r - 1];
            if (dj < 7) nb |= cur[r + 1];
            if (dk > 0) nb |= cur[r - 8];
            if (dk < 7) nb |= cur[r + 8];
            const uint64_t g = runs_hit(rest[r], nb & rest[r]);
            if (g != cur[r]) cur[r] = g, changed = true;
          }
      }
      for (int r = 0; r < kWords; ++r) rest[r] &= ~cur[r];
      out.insert(out.end(), cur, cur + kWords);
      ++c;
    }
  return c;
}

// The components of brick b's free voxels in `m` (mask() kind 2), or, for a
// brick wholly free (kind 1), its valid voxels as one component; `out` is
// cleared first. m is overwritten for kind 1.
void brick_components(const Bricks& g, uint64_t b, int kind, uint64_t* m, std::vector<uint64_t>& out) {
  out.clear();
  if (kind == 1) {
    g.valid(b, m);
    out.insert(out.end(), m, m + kWords);
  } else {
    components(m, out);
  }
}

uint64_t popcount(const uint64_t* m) {
  uint64_t c = 0;
  for (int r = 0; r < kWords; ++r) c += uint64_t(__builtin_popcountll(m[r]));
  return c;
}

// The voxel of component m nearest its centroid (the first in scan order on
// a tie): a sample of the component that a corner of the brick would bias.
void central_voxel(const uint64_t* m, int& r_out, int& bit_out) {
  int64_t sx = 0, sy = 0, sz = 0, n = 0;
  for (int r = 0; r < kWords; ++r)
    for (uint64_t x = m[r]; x; x &= x - 1) sx += __builtin_ctzll(x), sy += r & 7, sz += r >> 3, ++n;
  int64_t best = INT64_MAX;
  r_out = 0, bit_out = 0;
  for (int r = 0; r < kWords; ++r)
    for (uint64_t x = m[r]; x; x &= x - 1) {
      const int64_t bit = __builtin_ctzll(x);
      const int64_t dx = bit * n - sx, dy = (r & 7) * n - sy, dz = (r >> 3) * n - sz;
      const int64_t d = dx * dx + dy * dy + dz * dz;
      if (d < best) best = d, r_out = r, bit_out = int(bit);
    }
}

// First and last voxel of a component.
void end_voxels(const uint64_t* m, int& r0, int& b0, int& r1, int& b1) {
  r0 = 0;
  while (!m[r0]) ++r0;
  b0 = __builtin_ctzll(m[r0]);
  r1 = kWords - 1;
  while (!m[r1]) --r1;
  b1 = 63 - __builtin_clzll(m[r1]);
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

// The 6-connected regions of a voxel mask over all bricks. mask(b, words)
// says, for brick b, 0 (empty), 1 (every valid voxel) or 2 (the words given).
// A node is one component of one brick's mask (a full brick is one node);
// nodes of face-adjacent bricks whose voxels touch across the face are
// joined.
struct Regions {
  std::vector<uint64_t> offset;  // first node of each brick (count + 1)
  std::vector<uint32_t> parent;
  uint32_t root(uint64_t node) { return uf_find(parent.data(), uint32_t(node)); }
};

template <class Mask>
Regions regions(const Bricks& g, Mask&& mask) {
  Regions R;
  R.offset.assign(size_t(g.count) + 1, 0);
  // parallel_error.hpp: nothing may leave a region (components() allocates).
  ParallelError pe_count;
#pragma omp parallel
  {
    std::vector<uint64_t> comps;
    uint64_t m[kWords];
#pragma omp for schedule(dynamic, 4096)
    for (int64_t b = 0; b < int64_t(g.count); ++b) {
      if (pe_count.skips(b)) continue;
      pe_count.run(b, [&] {
        const int kind = mask(uint64_t(b), m);
        if (kind == 1) R.offset[size_t(b) + 1] = 1;
        else if (kind == 2) comps.clear(), R.offset[size_t(b) + 1] = components(m, comps);
      });
    }
  }
  pe_count.rethrow();
  for (size_t b = 1; b < R.offset.size(); ++b) R.offset[b] += R.offset[b - 1];
  if (R.offset.back() >= (uint64_t(1) << 32) - 1)
    throw std::runtime_error("mesh voxeliser: more than 2^32 regions of bricks");
  R.parent.resize(size_t(R.offset.back()));
  for (size_t i = 0; i < R.parent.size(); ++i) R.parent[i] = uint32_t(i);
  uint32_t* P = R.parent.data();
  ParallelError pe_join;
#pragma omp parallel
  {
    std::vector<uint64_t> ca, cb;
    uint64_t m[kWords];
#pragma omp for schedule(dynamic, 4096)
    for (int64_t bb = 0; bb < int64_t(g.count); ++bb) {
      if (pe_join.skips(bb)) continue;
      pe_join.run(bb, [&] {
        const uint64_t b = uint64_t(bb);
        const uint64_t na = R.offset[b + 1] - R.offset[b];
        if (na == 0) return;
        const int ka = mask(b, m);
        brick_components(g, b, ka, m, ca);
        int64_t bw, bj, bk;
        g.coords(b, bw, bj, bk);
        for (int ax = 0; ax < 3; ++ax) {
          if ((ax == 0 && bw + 1 >= g.bx) || (ax == 1 && bj + 1 >= g.by) || (ax == 2 && bk + 1 >= g.bz)) continue;
          const uint64_t nb = g.id(bw + (ax == 0), bj + (ax == 1), bk + (ax == 2));
          const uint64_t nn = R.offset[nb + 1] - R.offset[nb];
          if (nn == 0) continue;
          const int kb = mask(nb, m);
          if (ka == 1 && kb == 1) {
            uf_unite(P, uint32_t(R.offset[b]), uint32_t(R.offset[nb]));
            continue;
          }
          brick_components(g, nb, kb, m, cb);
          for (uint64_t x = 0; x < na; ++x)
            for (uint64_t y = 0; y < nn; ++y) {
              const uint64_t* A = ca.data() + x * kWords;
              const uint64_t* B = cb.data() + y * kWords;
              bool touch = false;
              for (int q = 0; q < 8 && !touch; ++q)
                for (int s = 0; s < 8 && !touch; ++s) {
                  const int r = q * 8 + s;
                  if (ax == 0) touch = ((A[r] >> 63) & B[r] & 1u) != 0;
                  else if (ax == 1) touch = s == 7 && (A[r] & B[r - 7]) != 0;
                  else touch = q == 7 && (A[r] & B[r - 56]) != 0;
                }
              if (touch) uf_unite(P, uint32_t(R.offset[b] + x), uint32_t(R.offset[nb] + y));
            }
        }
      });
    }
  }
  pe_join.rethrow();
  return R;
}


// ---- orientation --------------------------------------------------------------
// The winding number needs triangles that agree on which side is out; a mesh
// exported as a soup, or with some faces flipped, does not. Triangles that
// share an edge (corners welded by exact position; an edge of exactly two
// triangles) are made to traverse it in opposite directions, patch by patch;
// then each patch is turned outwards by an area-weighted vote of rays cast
// from its triangles' centroids along their normals: a normal whose ray
// crosses the surface an even number of times (escapes) points out.

struct EmbreeError {
  std::string msg;
};
void on_embree_error(void* user, RTCError, const char* str) {
  auto* e = static_cast<EmbreeError*>(user);
  if (e->msg.empty()) e->msg = str ? str : "unknown Embree error";
}

struct CountContext {
  RTCIntersectContext ctx;  // first member: Embree hands this pointer back
  std::vector<float>* hits;
  // A failed push_back, kept here and rethrown by the caller after
  // rtcIntersect1: an exception must not cross Embree (a stock build's API
  // functions catch it and only report it to the device's error function,
  // so the ray would count too few crossings without a word).
  std::exception_ptr error;
};
void count_hit(const RTCFilterFunctionNArguments* args) {
  auto* c = reinterpret_cast<CountContext*>(args->context);
  for (unsigned i = 0; i < args->N; ++i) {
    if (args->valid[i] != -1) continue;
    if (!c->error) {
      try {
        c->hits->push_back(RTCRayN_tfar(args->ray, args->N, i));
      } catch (...) {
        c->error = std::current_exception();
      }
    }
    args->valid[i] = 0;  // reject: keep traversing, so every crossing is seen
  }
}

// corners: 3 per triangle, in cell units from the grid's low corner; flipped
// in place where needed. Returns how many triangles were flipped.
uint64_t orient(std::vector<Vec3>& corners, const std::string& what) {
  const size_t n = corners.size() / 3;
  // Weld corners by exact position.
  std::vector<uint32_t> vid(corners.size());
  {
    struct H {
      size_t operator()(const Vec3& p) const {
        uint64_t a, b, c;
        std::memcpy(&a, &p.x, 8), std::memcpy(&b, &p.y, 8), std::memcpy(&c, &p.z, 8);
        return size_t((a * 0x9E3779B97F4A7C15ull) ^ (b * 0xC2B2AE3D27D4EB4Full) ^ (c * 0x165667B19E3779F9ull));
      }
    };
    struct E {
      bool operator()(const Vec3& p, const Vec3& q) const { return p.x == q.x && p.y == q.y && p.z == q.z; }
    };
    std::unordered_map<Vec3, uint32_t, H, E> ids;
    ids.reserve(corners.size());
    for (size_t c = 0; c < corners.size(); ++c) vid[c] = ids.emplace(corners[c], uint32_t(ids.size())).first->second;
  }
  // Edges: (low vertex, high vertex, triangle, forward) sorted.
  struct Edge {
    uint64_t key;
    uint32_t tri;
    uint8_t fwd;
  };
  std::vector<Edge> edges;
  edges.reserve(corners.size());
  for (size_t t = 0; t < n; ++t)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = vid[3 * t + size_t(e)], b = vid[3 * t + size_t((e + 1) % 3)];
      if (a == b) continue;
      edges.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), uint32_t(t), uint8_t(a < b)});
    }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) { return x.key != y.key ? x.key < y.key : x.tri < y.tri; });
  // Adjacency across manifold edges: (neighbour, same direction?) per triangle, CSR.
  std::vector<uint32_t> deg(n + 1, 0);
  for (size_t e = 0; e + 1 < edges.size();) {
    size_t f = e + 1;
    while (f < edges.size() && edges[f].key == edges[e].key) ++f;
    if (f - e == 2) ++deg[edges[e].tri + 1], ++deg[edges[e + 1].tri + 1];
    e = f;
  }
  for (size_t t = 1; t <= n; ++t) deg[t] += deg[t - 1];
  std::vector<std::pair<uint32_t, uint8_t>> adj(deg[n]);
  {
    std::vector<uint32_t> fill(deg.begin(), deg.end() - 1);
    for (size_t e = 0; e + 1 < edges.size();) {
      size_t f = e + 1;
      while (f < edges.size() && edges[f].key == edges[e].key) ++f;
      if (f - e == 2) {
        const Edge &x = edges[e], &y = edges[e + 1];
        const uint8_t same = x.fwd == y.fwd;
        adj[fill[x.tri]++] = {y.tri, same};
        adj[fill[y.tri]++] = {x.tri, same};
      }
      e = f;
    }
  }
  std::vector<Edge>().swap(edges);
  // Patches, each made consistent with its first triangle.
  std::vector<uint32_t> patch(n, UINT32_MAX);
  std::vector<uint8_t> flip(n, 0);
  uint32_t patches = 0;
  std::vector<uint32_t> queue;
  for (size_t s = 0; s < n; ++s) {
    if (patch[s] != UINT32_MAX) continue;
    patch[s] = patches;
    queue.assign(1, uint32_t(s));
    for (size_t qi = 0; qi < queue.size(); ++qi) {
      const uint32_t t = queue[qi];
      for (uint32_t a = deg[t]; a < deg[t + 1]; ++a) {
        const uint32_t u2 = adj[a].first;
        if (patch[u2] != UINT32_MAX) continue;
        patch[u2] = patches;
        flip[u2] = uint8_t(flip[t] ^ adj[a].second);
        queue.push_back(u2);
      }
    }
    ++patches;
  }
  // Ray vote per patch.
  EmbreeError eerr;
  RTCDevice dev = rtcNewDevice(nullptr);
  if (!dev) throw std::runtime_error(what + ": cannot start Embree");
  rtcSetDeviceErrorFunction(dev, on_embree_error, &eerr);
  RTCScene scene = rtcNewScene(dev);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION);
  RTCGeometry geom = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* vb = static_cast<float*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), n * 3));
  auto* ib = static_cast<unsigned*>(
      rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), n));
  if (!vb || !ib) {
    rtcReleaseGeometry(geom), rtcReleaseScene(scene), rtcReleaseDevice(dev);
    throw std::runtime_error(what + ": Embree could not allocate the mesh: " + eerr.msg);
  }
  for (size_t c = 0; c < corners.size(); ++c)
    vb[3 * c] = float(corners[c].x), vb[3 * c + 1] = float(corners[c].y), vb[3 * c + 2] = float(corners[c].z);
  for (size_t c = 0; c < corners.size(); ++c) ib[c] = unsigned(c);
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  rtcCommitScene(scene);
  if (!eerr.msg.empty()) {
    rtcReleaseScene(scene), rtcReleaseDevice(dev);
    throw std::runtime_error(what + ": Embree failed: " + eerr.msg);
  }
  // Tolerances relative to the mesh's extent, so that the vote does not depend on the leaf.
  double ext = 0;
  {
    Vec3 lo = corners[0], hi = corners[0];
    for (const Vec3& c : corners)
      lo = {std::min(lo.x, c.x), std::min(lo.y, c.y), std::min(lo.z, c.z)},
      hi = {std::max(hi.x, c.x), std::max(hi.y, c.y), std::max(hi.z, c.z)};
    ext = norm(hi - lo);
  }
  const float tnear = float(1e-5 * ext), merge = float(1e-5 * ext);
  std::vector<double> vote(patches, 0.0);
  std::vector<int8_t> out(n, 0);
  ParallelError pe;  // parallel_error.hpp: nothing may leave the region
#pragma omp parallel
  {
    std::vector<float> hits;
    CountContext cc;
    rtcInitIntersectContext(&cc.ctx);
    cc.ctx.filter = count_hit;
    cc.hits = &hits;
#pragma omp for schedule(dynamic, 256)
    for (int64_t ti = 0; ti < int64_t(n); ++ti) {
      if (pe.skips(ti)) continue;
      pe.run(ti, [&] {
        const size_t t = size_t(ti);
        const Vec3 a = corners[3 * t], b = corners[3 * t + 1], c = corners[3 * t + 2];
        Vec3 nn = cross(b - a, c - a);
        const double len = norm(nn);
        if (!(len > 0)) return;
        nn = (flip[t] ? -1.0 : 1.0) / len * nn;
        // Off the axes a little, so that the ray does not run along a face.
        const Vec3 dir = normalized(nn + Vec3{1.3e-3, -0.7e-3, 0.9e-3});
        const Vec3 o = (1.0 / 3.0) * (a + b + c);
        RTCRayHit rh;
        rh.ray.org_x = float(o.x), rh.ray.org_y = float(o.y), rh.ray.org_z = float(o.z);
        rh.ray.dir_x = float(dir.x), rh.ray.dir_y = float(dir.y), rh.ray.dir_z = float(dir.z);
        rh.ray.tnear = tnear;
        rh.ray.tfar = INFINITY;
        rh.ray.time = 0, rh.ray.mask = 0xFFFFFFFFu, rh.ray.id = 0, rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
        hits.clear();
        rtcIntersect1(scene, &cc.ctx, &rh);
        if (cc.error) std::rethrow_exception(std::exchange(cc.error, nullptr));
        std::sort(hits.begin(), hits.end());
        // Hits closer than 1e-5 of the mesh's extent are one crossing (a shared edge or corner).
        size_t cross_n = 0;
        for (size_t h = 0; h < hits.size(); ++h)
          if (h == 0 || hits[h] - hits[h - 1] > merge) ++cross_n;
        out[t] = (cross_n & 1) ? -1 : 1;
      });
    }
  }
  rtcReleaseScene(scene);
  rtcReleaseDevice(dev);
  pe.rethrow();
  // Votes summed in triangle order (a fixed order: the same bits every run).
  for (size_t t = 0; t < n; ++t) {
    const Vec3 a = corners[3 * t], b = corners[3 * t + 1], c = corners[3 * t + 2];
    vote[patch[t]] += double(out[t]) * 0.5 * norm(cross(b - a, c - a));
  }
  uint64_t flipped = 0;
  for (size_t t = 0; t < n; ++t)
    if ((flip[t] != 0) != (vote[patch[t]] < 0)) std::swap(corners[3 * t + 1], corners[3 * t + 2]), ++flipped;
  return flipped;
}

}  // namespace

VoxelizeStats voxelize_mesh(const TriMesh& mesh, const VoxelizeOptions& opt,
                            const std::function<void(const Index3&, uint32_t)>& run,
                            std::vector<VoxelLabel>* labels) {
  auto t0 = std::chrono::steady_clock::now();
  auto since = [](std::chrono::steady_clock::time_point a) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - a).count();
  };
  const double h = opt.leaf;
  if (!(h > 0 && std::isfinite(h))) throw std::invalid_argument(opt.what + ": leaf size must be finite and > 0");
  VoxelizeStats st;
  st.triangles = mesh.triangles.size();

  // Vertices in cell units; non-degenerate triangles.
  std::vector<Vec3> u(mesh.vertices.size());
  for (size_t v = 0; v < u.size(); ++v) {
    const Vec3& p = mesh.vertices[v];
    if (!(std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)))
      throw std::runtime_error(opt.what + ": vertex " + std::to_string(v) + " is NaN or infinite");
    u[v] = {p.x / h, p.y / h, p.z / h};
  }
  std::vector<uint32_t> good;
  good.reserve(mesh.triangles.size());
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tr = mesh.triangles[t];
    if (tr[0] >= u.size() || tr[1] >= u.size() || tr[2] >= u.size())
      throw std::runtime_error(opt.what + ": triangle " + std::to_string(t) + " names a vertex that does not exist");
    Vec3 a = u[tr[0]], b = u[tr[1]], c = u[tr[2]];
    Vec3 f0 = b - a, f1 = c - b, f2 = a - c;
    double scale = dot(f0, f0) + dot(f1, f1) + dot(f2, f2);
    if (!(norm(cross(f0, f1)) > 1e-12 * scale) || scale == 0) {
      ++st.degenerate;
      continue;
    }
    good.push_back(uint32_t(t));
    for (const Vec3& p : {a, b, c})
      for (int ax = 0; ax < 3; ++ax) lo[ax] = std::min(lo[ax], p[ax]), hi[ax] = std::max(hi[ax], p[ax]);
  }
  if (good.empty())
    throw std::runtime_error(opt.what + ": all " + std::to_string(st.triangles) +
                             " triangles are degenerate (zero area); nothing to voxelise");
  int64_t L[3];
  Bricks g;
  for (int ax = 0; ax < 3; ++ax) {
    double l = std::floor(lo[ax]), u1 = std::floor(hi[ax]);
    if (!(l >= -32768 && u1 <= 32767))
      throw std::runtime_error(opt.what + ": at leaf " + num(h) + " m the mesh spans voxel indices " + num(l) + " .. " +
                               num(u1) + " along " + "xyz"[ax] +
                               ", outside the OctoMap key range -32768 .. 32767; use a coarser leaf");
    L[ax] = int64_t(l);
    g.n[ax] = int64_t(u1) - L[ax] + 1;
  }
  st.nx = g.n[0], st.ny = g.n[1], st.nz = g.n[2];
  g.bx = (g.n[0] + 63) / 64, g.by = (g.n[1] + 7) / 8, g.bz = (g.n[2] + 7) / 8;
  g.count = uint64_t(g.bx) * uint64_t(g.by) * uint64_t(g.bz);
  st.bricks = g.count;
  const std::string what = opt.what + " at leaf " + num(h) + " m (" + std::to_string(g.n[0]) + " x " +
                           std::to_string(g.n[1]) + " x " + std::to_string(g.n[2]) + " voxels to classify)";
  // Per brick: its state, and at the peak (the region passes) a node offset
  // and a union-find parent; per triangle the orientation pass (welded
  // corners, edges, adjacency: about 256 bytes) and the tree. The bricks the
  // surface touches are counted next.
  const uint64_t per_brick = 4 + (opt.fill ? 8 + 4 + 1 : 0);
  const uint64_t base_bytes = g.count * per_brick + uint64_t(u.size()) * sizeof(Vec3) +
                              (opt.fill ? WindingNumber::bytes_for(good.size()) + good.size() * 256 : 0);
  st.work_bytes = base_bytes;
  require_memory(st.work_bytes, what);
  g.top.assign(size_t(g.count), kOutside);

  // ---- the bricks the surface touches (a closed box test per brick, widened
  // by 1/100 voxel so that every cell the exact test below accepts has its brick)
  const int nthreads = omp_get_max_threads();
  // Not wrapped in a ParallelError: arithmetic and atomics on memory
  // allocated above, nothing in the loop throws.
#pragma omp parallel for schedule(dynamic, 256)
  for (int64_t gi = 0; gi < int64_t(good.size()); ++gi) {
    const auto& tr = mesh.triangles[good[size_t(gi)]];
    const Vec3 a = u[tr[0]], b = u[tr[1]], c = u[tr[2]];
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
  for (uint64_t b = 0; b < g.count; ++b)
    if (g.top[size_t(b)] != kOutside) g.top[size_t(b)] = kFirstSlot + uint32_t(g.slot_brick.size()), g.slot_brick.push_back(b);
  st.surface_bricks = g.slot_brick.size();
  // Each surface brick: shell and inside masks (1 KiB) and, in the region
  // passes, about two components of 512 bytes.
  st.work_bytes = base_bytes + st.surface_bricks * (opt.fill ? 2048 : 512);
  require_memory(st.work_bytes, what);
  g.shell.assign(g.slot_brick.size() * kWords, 0);

  // ---- shell: every cell a triangle overlaps ------------------------------
  std::vector<std::vector<std::pair<uint64_t, uint32_t>>> lab(opt.want_labels && labels ? nthreads : 0);
  std::atomic<bool> missed{false};
  ParallelError pe_shell;  // the labels' push_back allocates
#pragma omp parallel for schedule(dynamic, 256)
  for (int64_t gi = 0; gi < int64_t(good.size()); ++gi) {
    if (pe_shell.skips(gi)) continue;
    pe_shell.run(gi, [&] {
      const uint32_t t = good[size_t(gi)];
      const auto& tr = mesh.triangles[t];
      const Vec3 a = u[tr[0]], b = u[tr[1]], c = u[tr[2]];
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
      auto* mine = lab.empty() ? nullptr : &lab[size_t(omp_get_thread_num())];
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
                               mesh.material.empty() ? 0u : mesh.material[t]});
          }
        }
      }
    });
  }
  pe_shell.rethrow();
  if (missed) throw std::logic_error(opt.what + ": a shell voxel fell outside the bricks found for its triangle");
  for (uint64_t wd : g.shell) st.shell += uint64_t(__builtin_popcountll(wd));
  st.seconds_shell = since(t0);

  if (opt.fill) {
    // ---- winding number: a tree over the triangles, in cell units from the
    // grid's low corner (small numbers keep rounding small).
    auto t1 = std::chrono::steady_clock::now();
    std::vector<Vec3> corners;
    corners.reserve(good.size() * 3);
    for (uint32_t t : good)
      for (int v = 0; v < 3; ++v) {
        const Vec3 p = u[mesh.triangles[t][size_t(v)]];
        corners.push_back({p.x - double(L[0]), p.y - double(L[1]), p.z - double(L[2])});
      }
    st.flipped_triangles = orient(corners, opt.what);
    const WindingNumber wn(std::move(corners));
    // |w|: a closed part whose triangles all face inwards (left so by the
    // vote where it is nested in another) is solid too.
    auto wabs = [&](const Vec3& q) { return std::fabs(wn(q)); };
    const double thr = opt.winding_threshold, band = opt.refine_band;
    g.inside.assign(g.shell.size(), 0);
    uint64_t queries = 0, refined = 0;

    // Bricks the surface touches: each 6-connected component of free voxels
    // (within the brick) is judged by the winding number at its first voxel;
    // on a closed surface w is the same over the component (no triangle
    // meets the segment between two face-adjacent free centres). A component
    // whose w lies within `band` of the threshold (near a hole, an open
    // sheet) is judged voxel by voxel.
    // Surface brick s is work item s, tile ti item slots + ti (parallel_error.hpp).
    const int64_t slots = int64_t(g.slot_brick.size());
    ParallelError pe_classify;
#pragma omp parallel reduction(+ : queries, refined)
    {
      std::vector<uint64_t> comps;
      uint64_t m[kWords];
#pragma omp for schedule(dynamic, 16)
      for (int64_t s = 0; s < int64_t(g.slot_brick.size()); ++s) {
        if (pe_classify.skips(s)) continue;
        pe_classify.run(s, [&] {
          if (s == 0 && test_fault("mesh-classify")) throw std::bad_alloc();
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
            // Voxel by voxel only near the level set: w is sampled on a lattice
            // of every 4th voxel (x 0, 4, .., 60, 63; y and z 0, 4, 7) where the
            // component has a voxel; a lattice cell whose samples in the
            // component agree, clear of the threshold by kCell, takes their
            // side; the voxels of any other cell are judged one by one.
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
        });
      }
      // The other bricks, in boxes of bricks the surface does not touch: w
      // is harmonic there. A box whose eight corners and centre agree (within
      // kAgree) and lie clear of the threshold (by kClear) is decided as a
      // whole; any other is halved along its longest side, down to single
      // bricks, each decided by the query at its centre (on a closed surface w
      // is the same over the whole brick). Far from the surface one query
      // decides thousands of bricks.
      constexpr double kAgree = 0.1, kClear = 0.25;
      const int64_t tile[3] = {2, 16, 16};  // 128 x 128 x 128 voxels
      const int64_t tn[3] = {(g.bx + tile[0] - 1) / tile[0], (g.by + tile[1] - 1) / tile[1],
                             (g.bz + tile[2] - 1) / tile[2]};
      const int64_t tiles = tn[0] * tn[1] * tn[2];
      std::vector<std::array<int64_t, 6>> todo;
#pragma omp for schedule(dynamic, 1)
      for (int64_t ti = 0; ti < tiles; ++ti) {
        if (pe_classify.skips(slots + ti)) continue;
        pe_classify.run(slots + ti, [&] {
          const int64_t tw = ti % tn[0], tj = (ti / tn[0]) % tn[1], tk = ti / (tn[0] * tn[1]);
          todo.clear();
          todo.push_back({tw * tile[0], tj * tile[1], tk * tile[2], std::min(g.bx, (tw + 1) * tile[0]),
                          std::min(g.by, (tj + 1) * tile[1]), std::min(g.bz, (tk + 1) * tile[2])});
          while (!todo.empty()) {
            const auto B = todo.back();
            todo.pop_back();
            const int64_t nbx = B[3] - B[0], nby = B[4] - B[1], nbz = B[5] - B[2];
            const double x0 = double(B[0] * 64), x1 = double(std::min(B[3] * 64, g.n[0]));
            const double y0 = double(B[1] * 8), y1 = double(std::min(B[4] * 8, g.n[1]));
            const double z0 = double(B[2] * 8), z1 = double(std::min(B[5] * 8, g.n[2]));
            if (nbx * nby * nbz == 1) {
              uint32_t& st1 = g.top[size_t(g.id(B[0], B[1], B[2]))];
              if (st1 != kOutside) continue;  // a surface brick
              ++queries;
              if (wabs({0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)}) > thr) st1 = kInside;
              continue;
            }
            bool surface = false;
            for (int64_t bk = B[2]; bk < B[5] && !surface; ++bk)
              for (int64_t bj = B[1]; bj < B[4] && !surface; ++bj)
                for (int64_t bw = B[0]; bw < B[3] && !surface; ++bw) surface = g.top[size_t(g.id(bw, bj, bk))] >= kFirstSlot;
            if (!surface) {
              double wmin = wabs({0.5 * (x0 + x1), 0.5 * (y0 + y1), 0.5 * (z0 + z1)}), wmax = wmin;
              for (int c = 0; c < 8; ++c) {
                const double w = wabs({c & 1 ? x1 : x0, c & 2 ? y1 : y0, c & 4 ? z1 : z0});
                wmin = std::min(wmin, w), wmax = std::max(wmax, w);
              }
              queries += 9;
              if (wmax - wmin < kAgree && (wmin > thr + kClear || wmax < thr - kClear)) {
                const uint32_t v = wmin > thr ? kInside : kOutside;
                for (int64_t bk = B[2]; bk < B[5]; ++bk)
                  for (int64_t bj = B[1]; bj < B[4]; ++bj)
                    for (int64_t bw = B[0]; bw < B[3]; ++bw) g.top[size_t(g.id(bw, bj, bk))] = v;
                continue;
              }
            }
            // Halve the longest side (in voxels) that spans more than one brick.
            int ax = -1;
            double best = 0;
            const int64_t nb[3] = {nbx, nby, nbz};
            const double ext[3] = {x1 - x0, y1 - y0, z1 - z0};
            for (int a2 = 0; a2 < 3; ++a2)
              if (nb[a2] > 1 && ext[a2] > best) best = ext[a2], ax = a2;
            auto lo = B, hi = B;
            const int64_t mid = B[size_t(ax)] + nb[ax] / 2;
            lo[size_t(ax) + 3] = mid, hi[size_t(ax)] = mid;
            todo.push_back(hi);
            todo.push_back(lo);
          }
        });
      }
    }
    pe_classify.rethrow();
    st.winding_queries = queries;
    st.refined_components = refined;
    st.seconds_winding = since(t1);
    auto t2 = std::chrono::steady_clock::now();

    // ---- open regions: a 6-connected region of inside voxels whose mean w
    // is below `min_region_winding` is the cavity of a bowl, a dish or an
    // open box (w rises above the threshold there too, the sheet or the walls
    // covering more than half of what its voxels see), not a solid, and is
    // dropped. A solid with cracks or small holes keeps w near 1 but close to
    // the holes. Sums in fixed point (2^-20), so that they add up to the same
    // bits in any order.
    {
      auto mask = [&](uint64_t b, uint64_t* m) {
        const uint32_t s = g.top[size_t(b)];
        if (s == kOutside) return 0;
        if (s == kInside) return 1;
        std::memcpy(m, &g.inside[size_t(s - kFirstSlot) * kWords], kWords * sizeof(uint64_t));
        return 2;
      };
      Regions R = regions(g, mask);
      // Statistics per node, then per region (its root).
      const uint64_t nodes = R.parent.size();
      std::vector<uint64_t> rcnt(size_t(nodes), 0), rw(size_t(nodes), 0);
      ParallelError pe_stats;  // parallel_error.hpp: components() allocates
#pragma omp parallel
      {
        std::vector<uint64_t> comps;
        uint64_t m[kWords];
#pragma omp for schedule(dynamic, 1024)
        for (int64_t bb = 0; bb < int64_t(g.count); ++bb) {
          if (pe_stats.skips(bb)) continue;
          pe_stats.run(bb, [&] {
            const uint64_t b = uint64_t(bb);
            const uint64_t nn = R.offset[b + 1] - R.offset[b];
            if (nn == 0) return;
            const int kind = mask(b, m);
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
          });
        }
      }
      pe_stats.rethrow();
      std::vector<uint8_t> drop(size_t(nodes), 0);
      for (uint64_t r = 0; r < nodes; ++r) {
        if (R.parent[size_t(r)] != r || rcnt[size_t(r)] == 0) continue;
        if (double(rw[size_t(r)]) < opt.min_region_winding * 1048576.0 * double(rcnt[size_t(r)])) {
          drop[size_t(r)] = 1;
          st.open_regions += 1;
          st.open_voxels += rcnt[size_t(r)];
        }
      }
      ParallelError pe_drop;  // parallel_error.hpp: components() allocates
#pragma omp parallel
      {
        std::vector<uint64_t> comps;
        uint64_t m[kWords];
#pragma omp for schedule(dynamic, 1024)
        for (int64_t bb = 0; bb < int64_t(g.count); ++bb) {
          if (pe_drop.skips(bb)) continue;
          pe_drop.run(bb, [&] {
            const uint64_t b = uint64_t(bb);
            const uint64_t nn = R.offset[b + 1] - R.offset[b];
            if (nn == 0) return;
            const int kind = mask(b, m);
            if (kind == 1) {
              if (drop[R.root(R.offset[b])]) g.top[size_t(b)] = kOutside;
              return;
            }
            comps.clear();
            components(m, comps);
            uint64_t* in = &g.inside[size_t(g.top[size_t(b)] - kFirstSlot) * kWords];
            for (uint64_t c = 0; c < nn; ++c)
              if (drop[R.root(R.offset[b] + c)])
                for (int r = 0; r < kWords; ++r) in[r] &= ~comps[c * kWords + size_t(r)];
          });
        }
      }
      pe_drop.rethrow();
    }

    // ---- enclosed pockets: free voxels the exterior (the free voxels
    // 6-connected to the grid's border) cannot reach are solid too: a cavity
    // sealed inside a part, or where overlapping parts of opposite
    // orientation cancel w.
    {
      auto mask = [&](uint64_t b, uint64_t* m) {
        const uint32_t s = g.top[size_t(b)];
        if (s == kInside) return 0;
        if (s == kOutside) return 1;
        g.valid(b, m);
        const uint64_t* sh = &g.shell[size_t(s - kFirstSlot) * kWords];
        const uint64_t* in = &g.inside[size_t(s - kFirstSlot) * kWords];
        for (int r = 0; r < kWords; ++r) m[r] &= ~(sh[r] | in[r]);
        return 2;
      };
      Regions R = regions(g, mask);
      const uint64_t nodes = R.parent.size();
      std::vector<uint8_t> open(size_t(nodes), 0);
      ParallelError pe_open;  // parallel_error.hpp: components() allocates
#pragma omp parallel
      {
        std::vector<uint64_t> comps;
        uint64_t m[kWords], bd[kWords];
#pragma omp for schedule(dynamic, 1024)
        for (int64_t bb = 0; bb < int64_t(g.count); ++bb) {
          if (pe_open.skips(bb)) continue;
          pe_open.run(bb, [&] {
            const uint64_t b = uint64_t(bb);
            const uint64_t nn = R.offset[b + 1] - R.offset[b];
            if (nn == 0) return;
            int64_t bw, bj, bk;
            g.coords(b, bw, bj, bk);
            if (!(bw == 0 || bj == 0 || bk == 0 || bw == g.bx - 1 || bj == g.by - 1 || bk == g.bz - 1)) return;
            g.border(b, bd);
            const int kind = mask(b, m);
            brick_components(g, b, kind, m, comps);
            for (uint64_t c = 0; c < nn; ++c) {
              bool touches = false;
              for (int r = 0; r < kWords && !touches; ++r) touches = (comps[c * kWords + size_t(r)] & bd[r]) != 0;
              if (touches) __atomic_store_n(&open[R.root(R.offset[b] + c)], uint8_t(1), __ATOMIC_RELAXED);
            }
          });
        }
      }
      pe_open.rethrow();
      uint64_t pockets = 0;
      ParallelError pe_pockets;  // parallel_error.hpp: components() allocates
#pragma omp parallel reduction(+ : pockets)
      {
        std::vector<uint64_t> comps;
        uint64_t m[kWords];
#pragma omp for schedule(dynamic, 1024)
        for (int64_t bb = 0; bb < int64_t(g.count); ++bb) {
          if (pe_pockets.skips(bb)) continue;
          pe_pockets.run(bb, [&] {
            const uint64_t b = uint64_t(bb);
            const uint64_t nn = R.offset[b + 1] - R.offset[b];
            if (nn == 0) return;
            const int kind = mask(b, m);
            if (kind == 1) {
              if (!open[R.root(R.offset[b])]) {
                g.valid(b, m);
                pockets += popcount(m);
                g.top[size_t(b)] = kInside;
              }
              return;
            }
            comps.clear();
            components(m, comps);
            uint64_t* in = &g.inside[size_t(g.top[size_t(b)] - kFirstSlot) * kWords];
            for (uint64_t c = 0; c < nn; ++c)
              if (!open[R.root(R.offset[b] + c)]) {
                pockets += popcount(&comps[c * kWords]);
                for (int r = 0; r < kWords; ++r) in[r] |= comps[c * kWords + size_t(r)];
              }
          });
        }
      }
      pe_pockets.rethrow();
      st.pocket_voxels = pockets;
    }
    st.seconds_regions = since(t2);
  }

  // ---- counts, then runs in spec order ---------------------------------------
  {
    uint64_t m[kWords];
    for (uint64_t b = 0; b < g.count; ++b) {
      const uint32_t s = g.top[size_t(b)];
      if (s == kInside) {
        g.valid(b, m);
        st.inside += popcount(m);
      } else if (s >= kFirstSlot && !g.inside.empty()) {
        st.inside += popcount(&g.inside[size_t(s - kFirstSlot) * kWords]);
      }
    }
  }
  st.occupied = st.shell + st.inside;
  {
    const uint64_t tail = (g.n[0] & 63) ? (uint64_t(1) << (g.n[0] & 63)) - 1 : ~uint64_t(0);
    for (int64_t k = 0; k < g.n[2]; ++k)
      for (int64_t j = 0; j < g.n[1]; ++j) {
        const int r = int((k & 7) * 8 + (j & 7));
        const uint32_t* tops = &g.top[size_t(g.id(0, j >> 3, k >> 3))];
        int64_t start = -1;
        for (int64_t w = 0; w < g.bx; ++w) {
          const uint32_t s = tops[w];
          uint64_t word = s == kOutside ? 0 : s == kInside ? ~uint64_t(0)
                                                         : g.shell[size_t(s - kFirstSlot) * kWords + size_t(r)] |
                                                               (g.inside.empty() ? 0 : g.inside[size_t(s - kFirstSlot) * kWords + size_t(r)]);
          if (w == g.bx - 1) word &= tail;
          // Runs across word boundaries: `start` carries an open run.
          int64_t i = 0;
          while (i < 64) {
            if (start < 0) {
              const uint64_t rest = word & (i ? ~uint64_t(0) << i : ~uint64_t(0));
              if (!rest) break;
              i = __builtin_ctzll(rest);
              start = w * 64 + i;
            }
            const uint64_t gap = ~word & (i ? ~uint64_t(0) << i : ~uint64_t(0));
            if (!gap) break;  // the run goes on into the next word
            i = __builtin_ctzll(gap);
            run(Index3{int32_t(start + L[0]), int32_t(j + L[1]), int32_t(k + L[2])}, uint32_t(w * 64 + i - start));
            start = -1;
          }
        }
        if (start >= 0)
          run(Index3{int32_t(start + L[0]), int32_t(j + L[1]), int32_t(k + L[2])}, uint32_t(g.n[0] - start));
      }
  }

  if (labels && opt.want_labels) {
    std::vector<std::pair<uint64_t, uint32_t>> all;
    for (auto& p : lab) all.insert(all.end(), p.begin(), p.end()), std::vector<std::pair<uint64_t, uint32_t>>().swap(p);
    std::sort(all.begin(), all.end());
    labels->clear();
    for (size_t q = 0; q < all.size(); ++q) {
      if (q > 0 && all[q].first == all[q - 1].first) continue;
      uint64_t li = all[q].first;
      int64_t i = int64_t(li % uint64_t(g.n[0]));
      int64_t j = int64_t((li / uint64_t(g.n[0])) % uint64_t(g.n[1]));
      int64_t k = int64_t(li / (uint64_t(g.n[0]) * uint64_t(g.n[1])));
      labels->push_back({Index3{int32_t(i + L[0]), int32_t(j + L[1]), int32_t(k + L[2])}, all[q].second});
    }
  }
  st.seconds = since(t0);
  return st;
}

}  // namespace graspmap::io
