// Orientation. The winding number needs triangles that agree on which side
// is out; a mesh exported as a soup, or with some faces flipped, does not.
// Triangles that share an edge (corners welded by exact position; an edge of
// exactly two triangles) are made to traverse it in opposite directions,
// patch by patch; then each patch is turned outwards by an area-weighted vote
// of rays cast from its triangles' centroids along their normals: a normal
// whose ray crosses the surface an even number of times (escapes) points out.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "embree_scene.hpp"
#include "graspmap/core/parallel_error.hpp"
#include "voxelize_internal.hpp"

namespace graspmap::io::voxelize_internal {

namespace {

// A triangle's edge between two welded vertices: key (low vertex << 32 |
// high vertex), the triangle, whether it runs from low to high.
struct Edge {
  uint64_t key;
  uint32_t tri;
  uint8_t fwd;
};

// Triangles across manifold edges: (neighbour, same direction?) per triangle,
// those of triangle t at [first[t], first[t + 1]).
struct Adjacency {
  std::vector<uint32_t> first;
  std::vector<std::pair<uint32_t, uint8_t>> next;
};

// Triangles made consistent with the first of their patch.
struct Patches {
  std::vector<uint32_t> patch;  // per triangle
  std::vector<uint8_t> flip;    // per triangle: turned against its patch's first
  uint32_t count = 0;
};

// The welded vertex of each corner (corners at exactly the same position share one).
std::vector<uint32_t> weld(const std::vector<Vec3>& corners);
// Every edge of the n triangles, sorted by key, then triangle.
std::vector<Edge> sorted_edges(const std::vector<uint32_t>& vid, size_t n);
// Across the edges of exactly two triangles.
Adjacency manifold_adjacency(const std::vector<Edge>& edges, size_t n);
Patches consistent_patches(const Adjacency& a, size_t n);
// Per triangle, turned as `flip` says: 1 where the ray along its normal
// escapes, -1 where it does not, 0 for no normal.
std::vector<int8_t> escape_votes(const std::vector<Vec3>& corners, const std::vector<uint8_t>& flip,
                                 const std::string& what);

}  // namespace

uint64_t orient(std::vector<Vec3>& corners, const std::string& what) {
  const size_t n = corners.size() / 3;
  const Patches p = consistent_patches(manifold_adjacency(sorted_edges(weld(corners), n), n), n);
  const std::vector<int8_t> out = escape_votes(corners, p.flip, what);
  // Votes summed in triangle order (a fixed order: the same bits every run).
  std::vector<double> vote(p.count, 0.0);
  for (size_t t = 0; t < n; ++t) {
    const Vec3 a = corners[3 * t], b = corners[3 * t + 1], c = corners[3 * t + 2];
    vote[p.patch[t]] += double(out[t]) * 0.5 * norm(cross(b - a, c - a));
  }
  uint64_t flipped = 0;
  for (size_t t = 0; t < n; ++t)
    if ((p.flip[t] != 0) != (vote[p.patch[t]] < 0)) std::swap(corners[3 * t + 1], corners[3 * t + 2]), ++flipped;
  return flipped;
}

namespace {

std::vector<uint32_t> weld(const std::vector<Vec3>& corners) {
  std::vector<uint32_t> vid(corners.size());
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
  return vid;
}

std::vector<Edge> sorted_edges(const std::vector<uint32_t>& vid, size_t n) {
  std::vector<Edge> edges;
  edges.reserve(vid.size());
  for (size_t t = 0; t < n; ++t)
    for (int e = 0; e < 3; ++e) {
      const uint32_t a = vid[3 * t + size_t(e)], b = vid[3 * t + size_t((e + 1) % 3)];
      if (a == b) continue;
      edges.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), uint32_t(t), uint8_t(a < b)});
    }
  std::sort(edges.begin(), edges.end(),
            [](const Edge& x, const Edge& y) { return x.key != y.key ? x.key < y.key : x.tri < y.tri; });
  return edges;
}

Adjacency manifold_adjacency(const std::vector<Edge>& edges, size_t n) {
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
  return {std::move(deg), std::move(adj)};
}

Patches consistent_patches(const Adjacency& adj, size_t n) {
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
      for (uint32_t a = adj.first[t]; a < adj.first[t + 1]; ++a) {
        const uint32_t u2 = adj.next[a].first;
        if (patch[u2] != UINT32_MAX) continue;
        patch[u2] = patches;
        flip[u2] = uint8_t(flip[t] ^ adj.next[a].second);
        queue.push_back(u2);
      }
    }
    ++patches;
  }
  return {std::move(patch), std::move(flip), patches};
}

// A ray's filter: every crossing's distance, the ray going on.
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


// Whether the ray from triangle t's centroid along its normal (turned where
// `flip` says, a little off the axes so that it does not run along a face)
// escapes: an even number of crossings, hits closer than `merge` being one.
int8_t escape_vote(RTCScene scene, CountContext& cc, const Vec3& a, const Vec3& b, const Vec3& c, bool flip,
                   float tnear, float merge) {
  Vec3 nn = cross(b - a, c - a);
  const double len = norm(nn);
  if (!(len > 0)) return 0;
  nn = (flip ? -1.0 : 1.0) / len * nn;
  const Vec3 dir = normalized(nn + Vec3{1.3e-3, -0.7e-3, 0.9e-3});
  const Vec3 o = (1.0 / 3.0) * (a + b + c);
  RTCRayHit rh = embree_ray(o, dir, tnear);
  cc.hits->clear();
  rtcIntersect1(scene, &cc.ctx, &rh);
  if (cc.error) std::rethrow_exception(std::exchange(cc.error, nullptr));
  std::vector<float>& hits = *cc.hits;
  std::sort(hits.begin(), hits.end());
  size_t cross_n = 0;
  for (size_t h = 0; h < hits.size(); ++h)
    if (h == 0 || hits[h] - hits[h - 1] > merge) ++cross_n;
  return (cross_n & 1) ? -1 : 1;
}

std::vector<int8_t> escape_votes(const std::vector<Vec3>& corners, const std::vector<uint8_t>& flip,
                                 const std::string& what) {
  const size_t n = corners.size() / 3;
  EmbreeSceneSpec spec;
  spec.flags = RTC_SCENE_FLAG_ROBUST | RTC_SCENE_FLAG_CONTEXT_FILTER_FUNCTION;
  spec.no_device = what + ": cannot start Embree";
  spec.no_buffers = what + ": Embree could not allocate the mesh: ";
  spec.refused = what + ": Embree failed: ";
  const EmbreeScene scene(spec, corners, nullptr);
  // Tolerances relative to the mesh's extent, so that the vote does not
  // depend on the leaf; hits closer than `merge` are one crossing (a shared
  // edge or corner).
  Vec3 lo = corners[0], hi = corners[0];
  for (const Vec3& c : corners)
    lo = {std::min(lo.x, c.x), std::min(lo.y, c.y), std::min(lo.z, c.z)},
    hi = {std::max(hi.x, c.x), std::max(hi.y, c.y), std::max(hi.z, c.z)};
  const double ext = norm(hi - lo);
  const float tnear = float(1e-5 * ext), merge = float(1e-5 * ext);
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
        out[t] = escape_vote(scene.scene(), cc, corners[3 * t], corners[3 * t + 1], corners[3 * t + 2], flip[t] != 0,
                             tnear, merge);
      });
    }
  }
  pe.rethrow();
  return out;
}

}  // namespace

}  // namespace graspmap::io::voxelize_internal
