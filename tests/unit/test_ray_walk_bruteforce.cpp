// The jaw-ray walk (ray_walk.hpp, spec section 5) against brute force that
// knows nothing of a DDA:
//
// * an exact slab oracle: for every cell of the ray's bounding box (grown by
//   one cell), the set of parameters t in [0, 1] whose point lies in the
//   half-open cell, as an interval with open or closed ends, in long double
//   (or, for rays on a lattice of h/4, in exact rational arithmetic). The
//   visited cells are the non-empty ones, in the order of their first point
//   (an interval that holds its lower end comes before one that does not:
//   at most one cell holds each point); the hit is the first occupied one
//   and its depth the lower end times the segment's length;
// * a dense point sampler in double: points A + (s/N)(B - A), s = 0..N, with
//   N = ceil(L / (h/1024)) (spacing at most h/1024), each point's cell
//   floor(x/h) per axis (spec section 1) tested against the occupied cells.
//   A point sampler finds no cell before the true first hit (its points are
//   the segment's), and it finds the hit cell itself when the segment's chord
//   through that cell is at least the spacing (a t-interval of length >= 1/N
//   holds some s/N); its depth is then at most one spacing late. Shorter
//   chords (grazed edges and corners) are what the slab oracle is for; the
//   counts of both kinds are checked to be substantial.
//
// Random oblique rays (fixed seeds) in random occupancy, near the origin and
// 300 m out; rays on a lattice of h/4 through cell edges and corners, fed to
// the walk at several leaf sizes and shifted by up to 1e-11 h (a hundredth of
// the spec's 1e-9 h tolerance, so that the rule makes them the exact rays);
// rays grazing faces at 3e-9 h to 1e-6 h (outside the tolerance: the exact
// geometry rules); hand cases of the tolerance rules; and the full probe of
// posed grippers on an asymmetric target against the oracle over all of
// each candidate's rays.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <numeric>
#include <random>
#include <tuple>
#include <vector>

#include "graspmap/pose.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/ray_walk.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

using LD = long double;

struct Cell {
  int64_t i, j, k;
  bool operator==(const Cell& o) const { return i == o.i && j == o.j && k == o.k; }
  bool operator<(const Cell& o) const { return std::tie(k, j, i) < std::tie(o.k, o.j, o.i); }
};
std::ostream& operator<<(std::ostream& os, const Cell& c) { return os << "(" << c.i << "," << c.j << "," << c.k << ")"; }

// ---- random occupancy: a hash of the cell -----------------------------------
uint64_t mix(uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
struct RandomOcc {
  uint64_t seed;
  double p;
  bool operator()(int64_t i, int64_t j, int64_t k) const {
    const uint64_t h = mix(seed ^ mix(uint64_t(i) * 0x100000001b3ull ^ mix(uint64_t(j) ^ mix(uint64_t(k)))));
    return double(h >> 11) * 0x1.0p-53 < p;
  }
};

// ---- exact rationals for lattice rays ---------------------------------------
struct Q {
  __int128 n = 0, d = 1;  // d > 0
  Q() = default;
  Q(int64_t a) : n(a), d(1) {}
  Q(__int128 a, __int128 b) : n(b < 0 ? -a : a), d(b < 0 ? -b : b) {}
  friend Q operator-(Q a, Q b) { return Q(a.n * b.d - b.n * a.d, a.d * b.d); }
  friend Q operator/(Q a, Q b) { return Q(a.n * b.d, a.d * b.n); }
  friend bool operator<(Q a, Q b) { return a.n * b.d < b.n * a.d; }
  friend bool operator==(Q a, Q b) { return a.n * b.d == b.n * a.d; }
  friend bool operator>(Q a, Q b) { return b < a; }
  friend bool operator<=(Q a, Q b) { return !(b < a); }
  LD value() const { return LD(double(n)) / LD(double(d)); }
};
LD value_of(const Q& q) { return q.value(); }

// ---- the slab oracle, generic in the number type ----------------------------
template <class T>
struct Iv {
  T lo, hi;
  bool lc = true, hc = true;  // lower / upper end included
  bool empty() const { return hi < lo || (lo == hi && !(lc && hc)); }
};
template <class T>
Iv<T> meet(const Iv<T>& a, const Iv<T>& b) {
  Iv<T> r;
  if (a.lo > b.lo) {
    r.lo = a.lo, r.lc = a.lc;
  } else if (b.lo > a.lo) {
    r.lo = b.lo, r.lc = b.lc;
  } else {
    r.lo = a.lo, r.lc = a.lc && b.lc;
  }
  if (a.hi < b.hi) {
    r.hi = a.hi, r.hc = a.hc;
  } else if (b.hi < a.hi) {
    r.hi = b.hi, r.hc = b.hc;
  } else {
    r.hi = a.hi, r.hc = a.hc && b.hc;
  }
  return r;
}
// The parameters t in [0, 1] at which a + t d lies in the half-open [f0, f1).
template <class T>
Iv<T> axis_iv(T a, T d, T f0, T f1) {
  Iv<T> r{T(0), T(1), true, true};
  if (d == T(0)) {
    if (!(f0 <= a && a < f1)) r = Iv<T>{T(1), T(0), false, false};
    return r;
  }
  Iv<T> s;
  if (T(0) < d) {
    s = Iv<T>{(f0 - a) / d, (f1 - a) / d, true, false};
  } else {
    s = Iv<T>{(f1 - a) / d, (f0 - a) / d, false, true};
  }
  return meet(r, s);
}

template <class T>
struct Visit {
  Cell c;
  Iv<T> t;
};

// Every cell the segment visits, in order. `faces(m)` is the lower face of
// cell m on one axis, `cell_lo/hi` the cell range to scan per axis.
template <class T, class Face>
std::vector<Visit<T>> oracle_visits(const T a[3], const T d[3], const int64_t lo[3], const int64_t hi[3], Face face) {
  std::vector<Iv<T>> per[3];
  for (int ax = 0; ax < 3; ++ax)
    for (int64_t m = lo[ax]; m <= hi[ax]; ++m) per[ax].push_back(axis_iv<T>(a[ax], d[ax], face(m), face(m + 1)));
  std::vector<Visit<T>> out;
  for (int64_t k = lo[2]; k <= hi[2]; ++k) {
    const Iv<T>& z = per[2][size_t(k - lo[2])];
    if (z.empty()) continue;
    for (int64_t j = lo[1]; j <= hi[1]; ++j) {
      const Iv<T> yz = meet(per[1][size_t(j - lo[1])], z);
      if (yz.empty()) continue;
      for (int64_t i = lo[0]; i <= hi[0]; ++i) {
        const Iv<T> t = meet(per[0][size_t(i - lo[0])], yz);
        if (!t.empty()) out.push_back({{i, j, k}, t});
      }
    }
  }
  std::sort(out.begin(), out.end(), [](const Visit<T>& x, const Visit<T>& y) {
    if (x.t.lo < y.t.lo || y.t.lo < x.t.lo) return x.t.lo < y.t.lo;
    return x.t.lc && !y.t.lc;
  });
  return out;
}

// The oracle of a segment in long double (no tolerance: rays tested with it
// keep every event far from every other face, see generic_margin).
// The spec's one unambiguous rule is applied here: a component whose change
// over the segment is below 1e-9 h is zero (the coordinate stays the start's).
void effective(const Vec3& A, const Vec3& B, double h, LD a[3], LD d[3]) {
  const double p[3] = {A.x, A.y, A.z}, q[3] = {B.x, B.y, B.z};
  for (int ax = 0; ax < 3; ++ax) {
    a[ax] = p[ax];
    d[ax] = LD(q[ax]) - LD(p[ax]);
    if (std::fabs(d[ax]) < LD(1e-9) * LD(h)) d[ax] = 0;
  }
}
std::vector<Visit<LD>> ld_visits(const Vec3& A, const Vec3& B, double h) {
  LD a[3], d[3];
  effective(A, B, h, a, d);
  int64_t lo[3], hi[3];
  for (int ax = 0; ax < 3; ++ax) {
    const LD e = a[ax] + d[ax];
    lo[ax] = int64_t(std::floor(std::min(a[ax], e) / LD(h))) - 1;
    hi[ax] = int64_t(std::floor(std::max(a[ax], e) / LD(h))) + 1;
  }
  return oracle_visits<LD>(a, d, lo, hi, [&](int64_t m) { return LD(m) * LD(h); });
}

// How far the segment keeps from the tolerance rules' business: the least
// distance, in units of h, of a start or end coordinate from a face, and of
// every other coordinate from a face where one coordinate crosses a face;
// and the least |change| of a moving axis. Rays with a margin far above the
// 1e-9 h tolerance (and far above double rounding) have one answer under
// any reading of the rule: the exact geometry's.
struct Margin {
  double face = INFINITY, move = INFINITY;
};
Margin generic_margin(const Vec3& A, const Vec3& B, double h) {
  Margin m;
  LD a[3], dd[3], b[3];
  effective(A, B, h, a, dd);
  for (int ax = 0; ax < 3; ++ax) b[ax] = a[ax] + dd[ax];
  auto dist = [&](LD x) {
    const LD u = x / LD(h);
    return double(std::fabs(u - std::round(u)));
  };
  for (int ax = 0; ax < 3; ++ax) {
    m.face = std::min({m.face, dist(a[ax]), dist(b[ax])});
    const LD d = dd[ax];
    if (d == 0) continue;
    m.move = std::min(m.move, double(std::fabs(d) / LD(h)));
    const LD lo = std::min(a[ax], b[ax]) / LD(h), hi = std::max(a[ax], b[ax]) / LD(h);
    for (int64_t f = int64_t(std::ceil(lo)); f <= int64_t(std::floor(hi)); ++f) {
      const LD t = (LD(f) * LD(h) - a[ax]) / d;
      for (int o = 0; o < 3; ++o)
        if (o != ax) m.face = std::min(m.face, dist(a[o] + t * dd[o]));
    }
  }
  return m;
}

// The engine's walk, recording every visited cell up to the hit.
struct Walked {
  RayHit hit;
  std::vector<Cell> seen;
};
template <class Occ>
Walked walk(const Vec3& A, const Vec3& B, double h, const Occ& occ) {
  Walked w;
  w.hit = walk_segment(A, B, h, [&](int32_t i, int32_t j, int32_t k) {
    w.seen.push_back({i, j, k});
    return occ(i, j, k);
  });
  return w;
}

// The dense sampler: the first sample point in an occupied cell.
struct Sampled {
  bool hit = false;
  Cell c{};
  double t = 0;
  uint64_t points = 0;
};
template <class Occ>
Sampled sample(const Vec3& A, const Vec3& B, double h, const Occ& occ, uint64_t N) {
  Sampled s;
  const double d[3] = {B.x - A.x, B.y - A.y, B.z - A.z};
  for (uint64_t q = 0; q <= N; ++q) {
    const double t = double(q) / double(N);
    const Cell c{int64_t(std::floor((A.x + t * d[0]) / h)), int64_t(std::floor((A.y + t * d[1]) / h)),
                 int64_t(std::floor((A.z + t * d[2]) / h))};
    ++s.points;
    if (occ(c.i, c.j, c.k)) {
      s.hit = true;
      s.c = c;
      s.t = t;
      return s;
    }
  }
  return s;
}

double length(const Vec3& A, const Vec3& B) {
  return std::sqrt((B.x - A.x) * (B.x - A.x) + (B.y - A.y) * (B.y - A.y) + (B.z - A.z) * (B.z - A.z));
}

double min_nonzero(const Vec3& v) {
  double m = INFINITY;
  for (double c : {v.x, v.y, v.z})
    if (c != 0) m = std::min(m, std::fabs(c));
  return m;
}

struct RandomRayStats {
  int rays = 0, tested = 0, hits = 0, sampled_hits = 0, short_chords = 0;
};

// Random oblique rays in random occupancy around cell `base`: the walk's
// visited cells, hit and depth against the slab oracle, and the sampler's.
RandomRayStats random_rays(uint32_t seed, double h, int64_t base, int count, bool planar) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const RandomOcc occ{seed * 7919u + 1, 0.06};
  RandomRayStats st;
  const double tol_margin = 1e-7;  // in h: 100 times the spec's tolerance
  for (int r = 0; r < count; ++r) {
    Vec3 dir;
    do {
      dir = {u(rng), u(rng), u(rng)};
      if (planar) {  // one or two components exactly zero
        const int z = int(rng() % 3);
        (z == 0 ? dir.x : z == 1 ? dir.y : dir.z) = 0;
        if (rng() % 3 == 0) (z == 0 ? dir.y : z == 1 ? dir.z : dir.x) = 0;
      }
    } while (norm(dir) < 0.3 || min_nonzero(dir) < 0.02 * norm(dir) ||
             (!planar && (dir.x == 0 || dir.y == 0 || dir.z == 0)));
    dir = normalized(dir);
    const double L = h * (2 + 10 * (u(rng) + 1) / 2);  // 2h .. 12h, like W / h of the presets
    const Vec3 A{(double(base) + 8 * u(rng)) * h, (double(base) + 8 * u(rng)) * h, (double(base) + 8 * u(rng)) * h};
    const Vec3 B{A.x + L * dir.x, A.y + L * dir.y, A.z + L * dir.z};
    ++st.rays;
    const Margin m = generic_margin(A, B, h);
    if (m.face < tol_margin || m.move < 1e-6) continue;
    ++st.tested;
    const auto vis = ld_visits(A, B, h);
    const Walked w = walk(A, B, h, occ);
    // The exact oracle's visits up to its first occupied cell.
    size_t first = vis.size();
    for (size_t v = 0; v < vis.size(); ++v)
      if (occ(vis[v].c.i, vis[v].c.j, vis[v].c.k)) {
        first = v;
        break;
      }
    const size_t upto = first == vis.size() ? vis.size() : first + 1;
    std::vector<Cell> want;
    for (size_t v = 0; v < upto; ++v) want.push_back(vis[v].c);
    EXPECT_EQ(w.seen, want) << "ray " << r << " seed " << seed << " A (" << A.x << ", " << A.y << ", " << A.z
                            << ") dir (" << dir.x << ", " << dir.y << ", " << dir.z << ")";
    EXPECT_EQ(w.hit.hit, first < vis.size()) << "ray " << r;
    if (w.hit.hit != (first < vis.size())) continue;
    const double Lr = length(A, B);
    // Depth: both are (face - a) / d of the same doubles; the walk's double
    // rounding is below 1e-15 of the coordinates, divided by the slowest
    // moving component (>= 0.02 here).
    const double scale = std::max({std::fabs(A.x), std::fabs(A.y), std::fabs(A.z)}) + Lr;
    const double depth_tol = 1e-13 * scale / 0.02 + 1e-15;
    if (w.hit.hit) {
      ++st.hits;
      EXPECT_EQ((Cell{w.hit.cell.i, w.hit.cell.j, w.hit.cell.k}), vis[first].c) << "ray " << r;
      EXPECT_NEAR(w.hit.t * Lr, double(vis[first].t.lo) * Lr, depth_tol) << "ray " << r;
    }
    // The sampler at a spacing of at most h/1024.
    const uint64_t N = uint64_t(std::ceil(Lr / (h / 1024)));
    const Sampled s = sample(A, B, h, occ, N);
    if (!w.hit.hit) {
      EXPECT_FALSE(s.hit) << "ray " << r << ": the sampler found an occupied cell the walk missed " << s.c;
      continue;
    }
    if (s.hit) ++st.sampled_hits;
    const double chord = double(vis[first].t.hi - vis[first].t.lo) * Lr;
    // No sample precedes the first hit.
    if (s.hit) {
      EXPECT_GE(s.t * Lr, w.hit.t * Lr - depth_tol) << "ray " << r;
    }
    if (chord >= 1.001 * Lr / double(N)) {
      EXPECT_TRUE(s.hit) << "ray " << r;
      EXPECT_EQ(s.c, (Cell{w.hit.cell.i, w.hit.cell.j, w.hit.cell.k})) << "ray " << r;
      EXPECT_LE(s.t * Lr - w.hit.t * Lr, Lr / double(N) + depth_tol) << "ray " << r;
    } else {
      ++st.short_chords;
    }
  }
  return st;
}

}  // namespace

TEST(RayBrute, RandomObliqueRaysNearTheOrigin) {
  int tested = 0, hits = 0, sampled = 0;
  for (const double h : {0.01, 0.0835 / 8, 0.0835 / 16, 1.0}) {
    const RandomRayStats st = random_rays(11 + uint32_t(h * 1000), h, -3, 2500, false);
    EXPECT_GE(st.tested, st.rays * 99 / 100) << h;
    tested += st.tested;
    hits += st.hits;
    sampled += st.sampled_hits;
  }
  RecordProperty("rays_tested", tested);
  RecordProperty("hits", hits);
  RecordProperty("sampled_hits", sampled);
  EXPECT_GE(tested, 9900);
  EXPECT_GT(hits, 3000);     // plenty of hits and of misses
  EXPECT_LT(hits, tested - 3000);
  EXPECT_GT(sampled, 3000);
}

TEST(RayBrute, RandomObliqueRaysFarFromTheOrigin) {
  // About 300 m out (h = W/8): coordinates of 3e4 cells.
  const RandomRayStats a = random_rays(21, 0.0835 / 8, 30000, 2000, false);
  const RandomRayStats b = random_rays(22, 0.01, -30000, 2000, false);
  RecordProperty("rays_tested", a.tested + b.tested);
  RecordProperty("hits", a.hits + b.hits);
  EXPECT_GE(a.tested + b.tested, 3960);
  EXPECT_GT(a.hits + b.hits, 1000);
}

TEST(RayBrute, RandomRaysInLatticePlanesAndAlongAxes) {
  // Direction components exactly 0 (a roll of 0 or 90 degrees about an
  // axis-aligned normal makes them): the constant coordinates decide the cells.
  const RandomRayStats a = random_rays(31, 0.0835 / 8, 5, 2000, true);
  const RandomRayStats b = random_rays(32, 0.01, -7000, 2000, true);
  RecordProperty("rays_tested", a.tested + b.tested);
  RecordProperty("hits", a.hits + b.hits);
  EXPECT_GE(a.tested + b.tested, 3960);
  EXPECT_GT(a.hits + b.hits, 1000);
}

namespace {

// ---- lattice rays: exact edges and corners ---------------------------------
// Coordinates are integers in units of h/4 (cells [4m, 4m + 4)); the oracle
// is exact (rationals). Each ray is fed to the walk at leaf h, offset by
// `base` cells, each end coordinate moved by up to `jitter` h.
struct LatticeStats {
  int rays = 0, edge_events = 0, corner_events = 0, hits = 0, face_starts = 0, face_ends = 0, zero_axes = 0;
};

int64_t floor_div(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

LatticeStats lattice_rays(uint32_t seed, int count, const std::vector<double>& leaves, int64_t base, double jitter) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  LatticeStats st;
  for (int r = 0; r < count; ++r) {
    int64_t a[3], d[3];
    // Half of the rays start on half-cells and step by even quarters, which
    // makes edges and corners of the lattice common; zero components too.
    const bool even = rng() % 2 == 0;
    do {
      for (int ax = 0; ax < 3; ++ax) {
        a[ax] = even ? 2 * (int64_t(rng() % 21) - 10) : int64_t(rng() % 41) - 20;
        const int64_t c = even ? 2 * (int64_t(rng() % 17) - 8) : int64_t(rng() % 33) - 16;
        d[ax] = (rng() % 5 == 0) ? 0 : c;
      }
    } while (d[0] == 0 && d[1] == 0 && d[2] == 0);
    const RandomOcc occ{seed * 104729u + uint64_t(r), 0.12};
    const Q qa[3] = {a[0], a[1], a[2]}, qd[3] = {d[0], d[1], d[2]};
    int64_t lo[3], hi[3];
    for (int ax = 0; ax < 3; ++ax) {
      lo[ax] = floor_div(std::min(a[ax], a[ax] + d[ax]), 4) - 1;
      hi[ax] = floor_div(std::max(a[ax], a[ax] + d[ax]), 4) + 1;
      st.face_starts += a[ax] % 4 == 0;
      st.face_ends += (a[ax] + d[ax]) % 4 == 0;
      st.zero_axes += d[ax] == 0;
    }
    const auto vis = oracle_visits<Q>(qa, qd, lo, hi, [](int64_t m) { return Q(4 * m); });
    // Events: the face crossings at each distinct t, and how many axes cross there.
    std::map<std::pair<int64_t, int64_t>, int> events;  // t = n/d reduced by hand below
    for (int ax = 0; ax < 3; ++ax) {
      if (d[ax] == 0) continue;
      for (int64_t f = floor_div(std::min(a[ax], a[ax] + d[ax]), 4) * 4; f <= std::max(a[ax], a[ax] + d[ax]); f += 4) {
        if (f < std::min(a[ax], a[ax] + d[ax])) continue;
        int64_t n = f - a[ax], dd = d[ax];
        if (dd < 0) n = -n, dd = -dd;
        const int64_t g = std::gcd(std::abs(n), dd);
        ++events[{n / g, dd / g}];
      }
    }
    for (const auto& e : events) {
      st.edge_events += e.second == 2;
      st.corner_events += e.second == 3;
    }
    // The exact visits up to the first occupied cell, shifted by base.
    size_t first = vis.size();
    for (size_t v = 0; v < vis.size(); ++v)
      if (occ(vis[v].c.i + base, vis[v].c.j + base, vis[v].c.k + base)) {
        first = v;
        break;
      }
    std::vector<Cell> want;
    for (size_t v = 0; v < std::min(vis.size(), first + 1); ++v)
      want.push_back({vis[v].c.i + base, vis[v].c.j + base, vis[v].c.k + base});
    st.hits += first < vis.size();
    for (const double h : leaves) {
      auto coord = [&](int64_t q) { return double(4 * base + q) * (h / 4) + jitter * h * u(rng); };
      const Vec3 A{coord(a[0]), coord(a[1]), coord(a[2])};
      const Vec3 B{coord(a[0] + d[0]), coord(a[1] + d[1]), coord(a[2] + d[2])};
      const Walked w = walk(A, B, h, occ);
      ++st.rays;
      EXPECT_EQ(w.seen, want) << "lattice ray " << r << " h " << h << " base " << base << ": a (" << a[0] << ", "
                              << a[1] << ", " << a[2] << ") d (" << d[0] << ", " << d[1] << ", " << d[2]
                              << ") quarters";
      EXPECT_EQ(w.hit.hit, first < vis.size());
      if (w.hit.hit && first < vis.size()) {
        EXPECT_EQ((Cell{w.hit.cell.i, w.hit.cell.j, w.hit.cell.k}), want.back());
        // Exact events are >= 1/1024 apart in t; the jitter moves them by
        // < 1e-9 in t, rounding far less.
        EXPECT_NEAR(w.hit.t, double(value_of(vis[first].t.lo)), 1e-9) << "lattice ray " << r << " h " << h;
      }
    }
  }
  return st;
}

}  // namespace

TEST(RayBrute, LatticeRaysThroughEdgesAndCornersExactly) {
  // h = 1 and 1/4: every coordinate and face exact in double.
  const LatticeStats st = lattice_rays(41, 5000, {1.0, 0.25}, 0, 0.0);
  RecordProperty("walks", st.rays);
  RecordProperty("edge_events", st.edge_events);
  RecordProperty("corner_events", st.corner_events);
  RecordProperty("hits", st.hits);
  EXPECT_GT(st.edge_events, 2000);
  EXPECT_GT(st.corner_events, 300);
  EXPECT_GT(st.face_starts, 1000);
  EXPECT_GT(st.face_ends, 1000);
  EXPECT_GT(st.zero_axes, 1000);
  EXPECT_GT(st.hits, 1000);
}

TEST(RayBrute, LatticeRaysWithinTheToleranceAtInexactLeaves) {
  // h = 0.01 and W/8, W/16: the lattice points are rounded (about 1e-16 of
  // the coordinates), near the origin and 300 m out; then every coordinate
  // moved by up to 1e-11 h: a hundredth of the tolerance, within which the
  // spec puts a coordinate on the face, so that the exact answer holds.
  const std::vector<double> leaves = {0.01, 0.0835 / 8, 0.0835 / 16};
  const LatticeStats a = lattice_rays(51, 2000, leaves, 0, 0.0);
  const LatticeStats b = lattice_rays(52, 2000, leaves, -37, 1e-11);
  const LatticeStats c = lattice_rays(53, 1500, leaves, 30000, 1e-11);
  RecordProperty("walks", a.rays + b.rays + c.rays);
  RecordProperty("edge_events", a.edge_events + b.edge_events + c.edge_events);
  RecordProperty("corner_events", a.corner_events + b.corner_events + c.corner_events);
  EXPECT_EQ(a.rays + b.rays + c.rays, 3 * 5500);
  EXPECT_GT(a.corner_events + b.corner_events + c.corner_events, 300);
  EXPECT_GT(a.edge_events + b.edge_events + c.edge_events, 2000);
}

TEST(RayBrute, GrazingRaysJustOutsideTheTolerance) {
  // Lattice rays shifted as a whole by 3e-9 h .. 1e-6 h per axis: every edge
  // and corner they met is now missed by more than the tolerance, so the
  // exact geometry decides again, cutting chords of nanometres through the
  // side cells (far below the sampler's spacing). The oracle is the long
  // double one; rays whose shift leaves an event within 2e-9 h are skipped.
  std::mt19937_64 rng(61);
  std::uniform_real_distribution<double> u(0, 1);
  int tested = 0, skipped = 0, short_cells = 0;
  for (int r = 0; r < 3000; ++r) {
    int64_t a[3], d[3];
    do {
      for (int ax = 0; ax < 3; ++ax) {
        a[ax] = int64_t(rng() % 41) - 20;
        d[ax] = int64_t(rng() % 17) - 8;
      }
    } while (d[0] == 0 && d[1] == 0 && d[2] == 0);
    const double h = (r % 2) ? 0.01 : 0.0835 / 8;
    double shift[3];
    for (double& s : shift) s = (rng() % 2 ? 1 : -1) * h * std::exp(std::log(3e-9) + u(rng) * (std::log(1e-6) - std::log(3e-9)));
    const Vec3 A{a[0] * (h / 4) + shift[0], a[1] * (h / 4) + shift[1], a[2] * (h / 4) + shift[2]};
    const Vec3 B{(a[0] + d[0]) * (h / 4) + shift[0], (a[1] + d[1]) * (h / 4) + shift[1],
                 (a[2] + d[2]) * (h / 4) + shift[2]};
    const Margin m = generic_margin(A, B, h);
    if (m.face < 2e-9) {
      ++skipped;
      continue;
    }
    ++tested;
    const RandomOcc occ{6100u + uint64_t(r), 0.15};
    const auto vis = ld_visits(A, B, h);
    const double Lr = length(A, B);
    size_t first = vis.size();
    for (size_t v = 0; v < vis.size(); ++v) {
      if (double(vis[v].t.hi - vis[v].t.lo) * Lr < 1e-6 * h) ++short_cells;
      if (occ(vis[v].c.i, vis[v].c.j, vis[v].c.k)) {
        first = v;
        break;
      }
    }
    std::vector<Cell> want;
    for (size_t v = 0; v < std::min(vis.size(), first + 1); ++v) want.push_back(vis[v].c);
    const Walked w = walk(A, B, h, occ);
    EXPECT_EQ(w.seen, want) << "grazing ray " << r << " margin " << m.face;
    ASSERT_EQ(w.hit.hit, first < vis.size());
    if (w.hit.hit) {
      EXPECT_NEAR(w.hit.t * Lr, double(vis[first].t.lo) * Lr, 1e-12 * h + 1e-15) << r;
    }
  }
  RecordProperty("rays_tested", tested);
  RecordProperty("skipped", skipped);
  RecordProperty("short_cells", short_cells);
  EXPECT_GT(tested, 2000);
  EXPECT_GT(short_cells, 300);  // side cells of missed edges and corners, visited along nanometres
  EXPECT_LT(skipped, 1000);
}

// ---- the tolerance rules by hand (h = 0.01, tolerance 1e-11) -----------------
// What is asserted is where every reading of spec section 5's rule agrees:
// constant coordinates near a face, components that change by less than
// the tolerance, start and end points near a face, and crossings that miss
// an edge or corner by less than the tolerance (they are the edge or corner;
// a hundredth of it in the lattice tests above). Left open on purpose: a
// coordinate that moves, but by little more than the tolerance over the
// whole ray (say y from 3h - 3e-9 h to 3h + 3e-9 h while x crosses four
// cells). "Within 1e-9 h of a face is on the face" applied to every point
// enters row 3 once y reaches 3h - 1e-9 h (t = 1/3); the walk applies it at
// its events and enters row 3 at the x crossing at t = 3/8 where y is
// within the tolerance; the exact geometry at t = 1/2. The spec does not
// say which; a point-wise reading would also put side cells on exact corner
// passes whose axes move at different speeds, which the spec's "exactly
// the cells that contain at least one point of the segment" rules out.
namespace {
std::vector<Cell> cells_of(const Vec3& A, const Vec3& B, double h) {
  return walk(A, B, h, [](int64_t, int64_t, int64_t) { return false; }).seen;
}
std::vector<Cell> row_x(std::initializer_list<int64_t> is, int64_t j, int64_t k) {
  std::vector<Cell> v;
  for (int64_t i : is) v.push_back({i, j, k});
  return v;
}
}  // namespace

TEST(RayBrute, ToleranceRulesByHand) {
  const double h = 0.01, e = 1e-9 * h;  // e: the spec's tolerance
  const double y3 = 3 * h, c = 0.5 * h;
  // A constant coordinate within the tolerance below a face is on the face
  // (the upper cell, half-open cells); twice the tolerance below is not.
  EXPECT_EQ(cells_of({c, y3 - 0.5 * e, c}, {4.5 * h, y3 - 0.5 * e, c}, h), row_x({0, 1, 2, 3, 4}, 3, 0));
  EXPECT_EQ(cells_of({c, y3 - 2 * e, c}, {4.5 * h, y3 - 2 * e, c}, h), row_x({0, 1, 2, 3, 4}, 2, 0));
  EXPECT_EQ(cells_of({c, y3 + 0.5 * e, c}, {4.5 * h, y3 + 0.5 * e, c}, h), row_x({0, 1, 2, 3, 4}, 3, 0));
  // A component whose change over the segment is below the tolerance is
  // zero: the start coordinate rules the whole ray, wherever its end lies.
  EXPECT_EQ(cells_of({c, y3 - 1.5 * e, c}, {4.5 * h, y3 - 0.7 * e, c}, h), row_x({0, 1, 2, 3, 4}, 2, 0));
  EXPECT_EQ(cells_of({c, y3 - 0.7 * e, c}, {4.5 * h, y3 - 1.5 * e, c}, h), row_x({0, 1, 2, 3, 4}, 3, 0));
  // ... also for a segment shorter than the tolerance: it visits its start
  // cell alone (cell 0 from 1.5e-9 h below the face, though its end is
  // within the tolerance of it; cell 1 from 0.3e-9 h below, though its end
  // lies 1.2e-9 h below).
  EXPECT_EQ(cells_of({h - 1.5 * e, c, c}, {h - 0.6 * e, c, c}, h), row_x({0}, 0, 0));
  EXPECT_EQ(cells_of({h - 0.3 * e, c, c}, {h - 1.2 * e, c, c}, h), row_x({1}, 0, 0));
  // A rising start within the tolerance below a face starts in the upper cell.
  EXPECT_EQ(cells_of({h - 0.5 * e, c, c}, {4.5 * h, c, c}, h), row_x({1, 2, 3, 4}, 0, 0));
  EXPECT_EQ(cells_of({h - 2 * e, c, c}, {4.5 * h, c, c}, h), row_x({0, 1, 2, 3, 4}, 0, 0));
  // A falling start within the tolerance below a face is on the face: the
  // upper cell is visited first, at depth 0, then the walk falls through.
  EXPECT_EQ(cells_of({y3 - 0.5 * e, c, c}, {c, c, c}, h), row_x({3, 2, 1, 0}, 0, 0));
  EXPECT_EQ(cells_of({y3 - 2 * e, c, c}, {c, c, c}, h), row_x({2, 1, 0}, 0, 0));
  {
    const auto only3 = [](int64_t i, int64_t, int64_t) { return i == 3; };
    const Walked w = walk({y3 - 0.5 * e, c, c}, {c, c, c}, h, only3);
    ASSERT_TRUE(w.hit.hit);
    EXPECT_EQ(w.hit.cell.i, 3);
    EXPECT_EQ(w.hit.t, 0.0);
    EXPECT_FALSE(walk({y3 - 2 * e, c, c}, {c, c, c}, h, only3).hit.hit);
  }
  // A rising end within the tolerance below a face reaches the upper cell;
  // twice the tolerance below does not.
  EXPECT_EQ(cells_of({c, c, c}, {2 * h - 0.5 * e, c, c}, h), row_x({0, 1, 2}, 0, 0));
  EXPECT_EQ(cells_of({c, c, c}, {2 * h - 2 * e, c, c}, h), row_x({0, 1}, 0, 0));
  // A falling end within the tolerance of a face (on either side) is on the
  // face, in the upper cell: the cell below is not reached. Beyond it is.
  EXPECT_EQ(cells_of({4.5 * h, c, c}, {2 * h + 0.5 * e, c, c}, h), row_x({4, 3, 2}, 0, 0));
  EXPECT_EQ(cells_of({4.5 * h, c, c}, {2 * h - 0.5 * e, c, c}, h), row_x({4, 3, 2}, 0, 0));
  EXPECT_EQ(cells_of({4.5 * h, c, c}, {2 * h - 2 * e, c, c}, h), row_x({4, 3, 2, 1}, 0, 0));
  // An edge missed by less than the tolerance is the edge: rising on x and
  // y along the diagonal 0.3e-9 h above the lattice line, no side cell.
  auto diag = [&](double g) { return cells_of({c, c + g, c}, {2.5 * h, 2.5 * h + g, c}, h); };
  const std::vector<Cell> exact = {{0, 0, 0}, {1, 1, 0}, {2, 2, 0}};
  EXPECT_EQ(diag(0), exact);
  EXPECT_EQ(diag(0.3 * e), exact);
  EXPECT_EQ(diag(-0.3 * e), exact);
  // Missed by 5e-9 h: the side cells, in the order of the exact geometry.
  EXPECT_EQ(diag(5 * e), (std::vector<Cell>{{0, 0, 0}, {0, 1, 0}, {1, 1, 0}, {1, 2, 0}, {2, 2, 0}}));
  EXPECT_EQ(diag(-5 * e), (std::vector<Cell>{{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {2, 1, 0}, {2, 2, 0}}));
  // Rising x, falling y through an edge: the edge point's own cell (x
  // advanced, y not yet) is visited, from 0.3e-9 h on either side too.
  auto anti = [&](double g) { return cells_of({c, 2.5 * h + g, c}, {2.5 * h, c + g, c}, h); };
  const std::vector<Cell> mixed = {{0, 2, 0}, {1, 2, 0}, {1, 1, 0}, {2, 1, 0}, {2, 0, 0}};
  EXPECT_EQ(anti(0), mixed);
  EXPECT_EQ(anti(0.3 * e), mixed);
  EXPECT_EQ(anti(-0.3 * e), mixed);
  // 5e-9 h below the edges: y falls first, the cell before x rises.
  EXPECT_EQ(anti(-5 * e), (std::vector<Cell>{{0, 2, 0}, {0, 1, 0}, {1, 1, 0}, {1, 0, 0}, {2, 0, 0}}));
  // Through a corner of the three axes, rising on x and z, falling on y.
  EXPECT_EQ(cells_of({c, 1.5 * h, c}, {1.5 * h, c, 1.5 * h}, h),
            (std::vector<Cell>{{0, 1, 0}, {1, 1, 1}, {1, 0, 1}}));
}

// ---- the full probe of a candidate against the oracle -----------------------

TEST(RayBrute, FullCandidatesOnAnAsymmetricTarget) {
  // An off-centre ellipsoid with a bump and a thin tilted fin (no symmetry),
  // robotiq-2f85 at h = W/12 (P = 5 x 3 = 15 pairs) and simple at W/10; the
  // normals are the shape's own for some voxels and random for the others,
  // with axis-aligned ones among them (rays in lattice planes).
  std::mt19937 rng(71);
  std::uniform_real_distribution<double> u(-1, 1);
  int candidates = 0, rays = 0, hits = 0, skipped = 0, with_normal = 0;
  for (const auto& [name, div] : std::vector<std::pair<std::string, double>>{{"robotiq-2f85", 12}, {"simple", 10}}) {
    const double h = 0.0835 / div;
    const Gripper gr = gripper_preset(name, h);
    VoxelSet set = test::voxels_where(h, {-16, -16, -16}, {16, 16, 16}, [&](const Vec3& q) {
      const double x = q.x / h - 1.3, y = q.y / h + 0.7, z = q.z / h - 0.4;
      const bool body = x * x / 81 + y * y / 36 + z * z / 20 < 1 + 0.2 * std::sin(0.7 * x) * std::cos(0.4 * y);
      const bool bump = (x - 6) * (x - 6) + (y - 2) * (y - 2) + (z + 3) * (z + 3) < 9;
      const bool fin = std::fabs(0.8 * x + 0.5 * y - 0.33 * z - 4) < 0.55 && std::fabs(z) < 12 && y > -14;
      return body || bump || fin;
    });
    OccupancyGrid g = build_grid(set, int32_t(std::ceil(gr.reach() / h)) + 2);
    Surface s = extract_surface(g);
    ASSERT_GT(s.voxels.size(), 200u);
    s.normals.assign(s.voxels.size(), Vec3{0, 0, 1});
    std::map<Cell, size_t> surface_index;
    for (size_t v = 0; v < s.voxels.size(); ++v) {
      surface_index[{s.voxels[v].i, s.voxels[v].j, s.voxels[v].k}] = v;
      const Vec3 cv = voxel_centre(s.voxels[v], h);
      const Vec3 out{cv.x / h - 1.3, cv.y / h + 0.7, cv.z / h - 0.4};
      if (v % 3 == 0) {
        s.normals[v] = normalized(Vec3{-out.x / 81, -out.y / 36, -out.z / 20});
      } else if (v % 3 == 1) {
        s.normals[v] = normalized(Vec3{u(rng), u(rng), u(rng)});
      } else {
        const int a = int(rng() % 3);
        const double sg = (rng() & 1) ? 1 : -1;
        s.normals[v] = {a == 0 ? sg : 0, a == 1 ? sg : 0, a == 2 ? sg : 0};
      }
    }
    auto occ = [&](int64_t i, int64_t j, int64_t k) {
      return g.in_bounds(int32_t(i), int32_t(j), int32_t(k)) && g.occupied(int32_t(i), int32_t(j), int32_t(k));
    };
    const ProbeSetup st = make_probe_setup(gr, h, GM_NEEDS_REGION | GM_NEEDS_BODY | GM_NEEDS_RAYS | GM_NEEDS_NORMALS);
    // The spec's ray grid, counted here.
    const uint32_t ny = uint32_t(std::max<long>(1, std::lround(gr.depth / h)));
    const uint32_t nz = uint32_t(std::max<long>(1, std::lround(gr.thickness / h)));
    ASSERT_EQ(st.rays(), 2 * ny * nz);
    std::vector<gm_ray> out(st.rays());
    for (size_t v = 0; v < s.voxels.size(); v += 3) {
      for (uint32_t roll = 0; roll < 4; ++roll) {
        const Frame f = candidate_frame(voxel_centre(s.voxels[v], h), s.normals[v], 0, roll, 4);
        gm_probes p{};
        probe_fast(g, s, st, f, p, out.data());
        ++candidates;
        uint32_t want_hits = 0, want_left = 0, want_right = 0, want_normal = 0;
        bool all_tested = true;
        for (uint32_t b = 0; b < ny; ++b)
          for (uint32_t cz = 0; cz < nz; ++cz) {
            // Pair b*nz + c at y_b = (b + 1/2) D/ny, z_c = -T/2 + (c + 1/2) T/nz;
            // left from x' = -W/2 to +W/2, right the other way.
            const LD yb = (LD(b) + 0.5L) * LD(gr.depth) / LD(ny), zc = -LD(gr.thickness) / 2 + (LD(cz) + 0.5L) * LD(gr.thickness) / LD(nz);
            auto at = [&](LD xp) {
              return Vec3{double(LD(f.o.x) + LD(f.x.x) * xp + LD(f.y.x) * yb + LD(f.z.x) * zc),
                          double(LD(f.o.y) + LD(f.x.y) * xp + LD(f.y.y) * yb + LD(f.z.y) * zc),
                          double(LD(f.o.z) + LD(f.x.z) * xp + LD(f.y.z) * yb + LD(f.z.z) * zc)};
            };
            const Vec3 L = at(-LD(gr.width) / 2), R = at(LD(gr.width) / 2);
            for (int side = 0; side < 2; ++side) {
              const gm_ray& got = out[2 * (b * nz + cz) + side];
              const Vec3 A = side == 0 ? L : R, B = side == 0 ? R : L;
              ++rays;
              const Margin m = generic_margin(A, B, h);
              if (m.face < 1e-7 || m.move < 1e-6) {
                ++skipped;
                all_tested = false;
                continue;
              }
              const auto vis = ld_visits(A, B, h);
              const Visit<LD>* first = nullptr;
              for (const auto& vv : vis)
                if (occ(vv.c.i, vv.c.j, vv.c.k)) {
                  first = &vv;
                  break;
                }
              ASSERT_EQ(bool(got.hit), first != nullptr) << name << " voxel " << v << " roll " << roll << " ray "
                                                         << 2 * (b * nz + cz) + side;
              if (!first) continue;
              ++want_hits;
              ++(side == 0 ? want_left : want_right);
              const double d = double(first->t.lo) * gr.width;
              EXPECT_NEAR(got.depth, d, 1e-9 * h) << name << " voxel " << v << " roll " << roll;
              auto it = surface_index.find(first->c);
              ASSERT_EQ(bool(got.has_normal), it != surface_index.end());
              if (it == surface_index.end()) continue;
              ++want_normal;
              // The angle of the oracle's cell's own normal (random normals:
              // this names the cell).
              const Vec3& n = s.normals[it->second];
              const double cs = std::fabs(n.x * f.x.x + n.y * f.x.y + n.z * f.x.z);
              EXPECT_NEAR(got.angle_deg, std::acos(std::min(1.0, cs)) * 180 / M_PI, 1e-6) << name << " voxel " << v;
            }
          }
        if (all_tested) {
          EXPECT_EQ(p.hits, want_hits);
          EXPECT_EQ(p.hits_left, want_left);
          EXPECT_EQ(p.hits_right, want_right);
          EXPECT_EQ(p.hits_with_normal, want_normal);
        }
        hits += int(want_hits);
        with_normal += int(want_normal);
      }
    }
  }
  RecordProperty("candidates", candidates);
  RecordProperty("rays", rays);
  RecordProperty("hits", hits);
  RecordProperty("skipped", skipped);
  EXPECT_GT(candidates, 400);
  EXPECT_GT(hits, rays / 5);
  EXPECT_GT(with_normal, hits / 4);
  EXPECT_LT(skipped, rays / 50);
}
