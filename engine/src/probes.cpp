#include "graspmap/probes.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "graspmap/surface_hash.hpp"

namespace graspmap {

gm_metric_context ProbeSetup::context() const {
  return {leaf, width, depth, thickness, pairs(), ny, nz};
}

double max_centres_in_box(const Box& b, double h, double eps) {
  // Each centre's cube of side h lies in the box grown by the cube, within
  // its Minkowski sum with the ball of radius r = h sqrt(3) / 2, whatever
  // the pose; the cubes are disjoint, so the centres are at most that
  // volume (Steiner's formula for a box) over h^3.
  const double a = b.hi.x - b.lo.x + 2 * eps, c = b.hi.y - b.lo.y + 2 * eps, d = b.hi.z - b.lo.z + 2 * eps;
  const double r = h * std::sqrt(3.0) / 2;
  const double v = a * c * d + 2 * (a * c + c * d + d * a) * r + M_PI * (a + c + d) * r * r + 4 * M_PI / 3 * r * r * r;
  return v / (h * h * h);
}

namespace {

// The largest of the 32-bit counts a candidate of g at leaf h can reach,
// as a double (never wrapped), and which one it is.
double max_probe_count(const Gripper& g, double h, uint32_t needs, std::string* which) {
  const double eps = 1e-6 * h;  // make_probe_setup's
  double most = max_centres_in_box(g.region(), h, eps);
  *which = "region_total (voxel centres in the jaw region)";
  if (needs & GM_NEEDS_BODY) {
    double body = 0;
    for (const Box& b : g.body) body += max_centres_in_box(b, h, eps);
    if (body > most) most = body, *which = "collisions (voxel centres in the body boxes)";
  }
  if (needs & (GM_NEEDS_RAYS | GM_NEEDS_NORMALS)) {
    const double rays = 2 * std::max(1.0, std::round(g.depth / h)) * std::max(1.0, std::round(g.thickness / h));
    if (rays > most) most = rays, *which = "rays (jaw rays per candidate)";
  }
  return most;
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

}  // namespace

void check_probe_counts(const Gripper& g, double h, uint32_t needs) {
  constexpr double kLimit = double(UINT32_MAX);
  std::string which;
  const double most = max_probe_count(g, h, needs, &which);
  if (most <= kLimit) return;
  // The coarsest leaf that fits, by bisection (the bound falls as h grows).
  double lo = h, hi = h;
  while (!(max_probe_count(g, hi, needs, &which) <= kLimit) && hi < 1e300) hi *= 2;
  for (int i = 0; i < 200 && hi > lo * (1 + 1e-9); ++i) {
    const double mid = 0.5 * (lo + hi);
    (max_probe_count(g, mid, needs, &which) <= kLimit ? hi : lo) = mid;
  }
  max_probe_count(g, h, needs, &which);
  throw std::runtime_error("gripper '" + g.name + "' at leaf " + num(h) + " m: a candidate's " + which +
                           " could reach " + num(most) + ", beyond the 4294967295 a probe count holds (32 bits in " +
                           "plugin ABI 1); use a leaf of at least " + num(hi * (1 + 1e-6)) +
                           " m or smaller gripper boxes");
}

uint32_t computed_terms(const ProbeSetup& setup) {
  uint32_t t = GM_TERM_REGION_TOTAL | GM_TERM_REGION_OCCUPIED;
  if (setup.needs & GM_NEEDS_BODY) t |= GM_TERM_COLLISIONS;
  if (setup.rays() > 0)
    t |= GM_TERM_RAYS | GM_TERM_HITS | GM_TERM_HITS_LEFT | GM_TERM_HITS_RIGHT | GM_TERM_HITS_WITH_NORMAL;
  return t;
}

ProbeSetup make_probe_setup(const Gripper& g, double leaf, uint32_t needs) {
  check_probe_counts(g, leaf, needs);
  ProbeSetup s;
  s.leaf = leaf;
  s.eps = 1e-6 * leaf;
  s.width = g.width;
  s.depth = g.depth;
  s.thickness = g.thickness;
  if (needs & (GM_NEEDS_NORMALS | GM_NEEDS_CONTACTS)) needs |= GM_NEEDS_RAYS;
  s.needs = needs | GM_NEEDS_REGION;
  s.boxes.leaf = leaf;
  s.boxes.eps = s.eps;
  s.boxes.region = g.region();
  s.boxes.nbody = (s.needs & GM_NEEDS_BODY) ? uint32_t(std::min(g.body.size(), kMaxBodyBoxes)) : 0u;
  for (uint32_t b = 0; b < s.boxes.nbody; ++b) {
    const Box& x = g.body[b];
    s.boxes.body[b] = x;
    const Box e = roll_envelope(x, 2 * s.eps + 1e-6 * leaf);
    auto vol = [](const Box& q) { return (q.hi.x - q.lo.x) * (q.hi.y - q.lo.y) * (q.hi.z - q.lo.z); };
    if (vol(e) <= 3 * vol(x)) s.envelopes.push_back({b, e});
  }
  set_jaws(s.boxes);
  s.ny = uint32_t(std::max<long>(1, std::lround(g.depth / leaf)));
  s.nz = uint32_t(std::max<long>(1, std::lround(g.thickness / leaf)));
  // Cell centres of the region's y-z face: y_b = (b + 1/2) D/ny,
  // z_c = -T/2 + (c + 1/2) T/nz; pair p = b*nz + c.
  for (uint32_t b = 0; b < s.ny; ++b)
    for (uint32_t c = 0; c < s.nz; ++c) {
      s.ray_y.push_back((double(b) + 0.5) * g.depth / double(s.ny));
      s.ray_z.push_back(-g.thickness / 2 + (double(c) + 0.5) * g.thickness / double(s.nz));
    }
  return s;
}

IndexRange box_index_range(const Box& b, const Frame& f, double h, double eps) {
  IndexRange r;
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (int c = 0; c < 8; ++c) {
    Vec3 p = frame_point(f, (c & 1) ? b.hi.x + eps : b.lo.x - eps,
                         (c & 2) ? b.hi.y + eps : b.lo.y - eps,
                         (c & 4) ? b.hi.z + eps : b.lo.z - eps);
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], p[a]);
      hi[a] = std::max(hi[a], p[a]);
    }
  }
  // Exactly the centres (i + 1/2) h inside the bounding box [lo, hi] of the
  // eps-widened posed box (the reference path's definition: every voxel
  // centre of the bounding box is looked up). `slack`, in voxels, covers only
  // the rounding of the corners and of box_contains (about 1e-15 of the
  // coordinates' magnitude), far below a voxel: no whole layer of centres
  // outside the bounding box is added.
  double mag = std::fabs(f.o.x) + std::fabs(f.o.y) + std::fabs(f.o.z);
  for (int a = 0; a < 3; ++a) mag = std::max(mag, std::max(std::fabs(lo[a]), std::fabs(hi[a])));
  const double slack = 1e-12 * mag / h + 1e-9;
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = int64_t(std::ceil(lo[a] / h - 0.5 - slack));
    r.hi[a] = int64_t(std::floor(hi[a] / h - 0.5 + slack));
  }
  return r;
}

namespace {

// One slab of a posed box along frame axis `ax`: the set of i in [lo, hi]
// whose centre passes both of box_contains' comparisons for that axis. The
// local coordinate is monotone in i (each rounding step is monotone), so the
// set is an interval; its ends are estimated in real arithmetic and then
// confirmed with the exact comparisons, stepping where the estimate is off.
struct Slab {
  Vec3 a;
  double lo, hi;  // already widened by eps
};

inline double slab_coord(const Slab& s, const Vec3& o, int64_t i, double qy, double qz, double h) {
  return local_coord(s.a, o, voxel_centre(int32_t(i), h), qy, qz);
}

void slab_interval(const Slab& s, const Vec3& o, double h, double qy, double qz, int64_t lo,
                   int64_t hi, int64_t& i0, int64_t& i1) {
  auto pass_lo = [&](int64_t i) { return !(slab_coord(s, o, i, qy, qz, h) < s.lo); };
  auto pass_hi = [&](int64_t i) { return !(slab_coord(s, o, i, qy, qz, h) > s.hi); };
  if (s.a.x == 0.0) {
    // The coordinate does not depend on i: all or nothing.
    if (pass_lo(lo) && pass_hi(lo)) {
      i0 = lo;
      i1 = hi;
    } else {
      i0 = hi + 1;
      i1 = hi;
    }
    return;
  }
  const double C = s.a.y * (qy - o.y) + s.a.z * (qz - o.z);
  auto solve = [&](double bound) {
    double x = ((bound - C) / s.a.x + o.x) / h - 0.5;
    if (!(x > double(lo) - 2)) return lo - 1;
    if (!(x < double(hi) + 2)) return hi + 1;
    return int64_t(std::floor(x));
  };
  // Rising coordinate: pass_lo holds from some i on, pass_hi up to some i.
  // Falling coordinate: the other way round.
  auto first_true = [&](auto pred, int64_t i) {  // pred false...true
    i = std::clamp<int64_t>(i, lo, hi + 1);
    while (i > lo && pred(i - 1)) --i;
    while (i <= hi && !pred(i)) ++i;
    return i;
  };
  auto last_true = [&](auto pred, int64_t i) {  // pred true...false
    i = std::clamp<int64_t>(i, lo - 1, hi);
    while (i < hi && pred(i + 1)) ++i;
    while (i >= lo && !pred(i)) --i;
    return i;
  };
  if (s.a.x > 0) {
    i0 = first_true(pass_lo, solve(s.lo));
    i1 = last_true(pass_hi, solve(s.hi));
  } else {
    i0 = first_true(pass_hi, solve(s.hi));
    i1 = last_true(pass_lo, solve(s.lo));
  }
}

}  // namespace

void row_interval(const Box& b, const Frame& f, double h, double eps, int32_t j, int32_t k,
                  int64_t lo, int64_t hi, int64_t& i0, int64_t& i1) {
  const double qy = voxel_centre(j, h), qz = voxel_centre(k, h);
  const Slab slabs[3] = {{f.x, b.lo.x - eps, b.hi.x + eps},
                         {f.y, b.lo.y - eps, b.hi.y + eps},
                         {f.z, b.lo.z - eps, b.hi.z + eps}};
  i0 = lo;
  i1 = hi;
  for (const Slab& s : slabs) {
    int64_t a, c;
    slab_interval(s, f.o, h, qy, qz, i0, i1, a, c);
    i0 = a;
    i1 = c;
    if (i0 > i1) return;
  }
}

// ---- the coarse brick index -----------------------------------------------

uint64_t BrickIndex::bytes_for(const GridShape& s, int x_shift) {
  const int64_t B = int64_t(1) << kShift, X = int64_t(1) << x_shift;
  return uint64_t((s.nx + X - 1) / X + 1) * uint64_t((s.ny + B - 1) / B + 1) * uint64_t((s.nz + B - 1) / B + 1) *
         sizeof(uint32_t);
}

template <class G>
BrickIndex::BrickIndex(const G& g) {
  const GridShape& sh = g.shape();
  v_.min = sh.min;
  v_.nx = sh.nx;
  v_.ny = sh.ny;
  v_.nz = sh.nz;
  // Over a sparse grid, one cell per sparse brick (64 long in x): the index
  // then costs what its top table does.
  v_.xs = std::is_same_v<G, SparseGrid> ? kSparseShiftX : kShift;
  v_.ys = kShift;
  const int64_t B = int64_t(1) << kShift, X = int64_t(1) << v_.xs;
  const int64_t bx = v_.bx = (v_.nx + X - 1) / X;
  const int64_t by = v_.by = (v_.ny + B - 1) / B;
  const int64_t bz = v_.bz = (v_.nz + B - 1) / B;
  if (v_.nx <= 0 || v_.ny <= 0 || v_.nz <= 0) return;
  // Flags first (one byte per brick), then the prefix sums in place.
  sat_.assign(size_t((bx + 1) * (by + 1) * (bz + 1)), 0u);
  auto cell = [&](int64_t x, int64_t y, int64_t z) -> uint32_t& {
    return sat_[size_t((z * (by + 1) + y) * (bx + 1) + x)];
  };
  const int per_word = int(64 / X);  // cells per word: 8, or 1 over a sparse grid
  const uint64_t cell_mask = X >= 64 ? ~uint64_t(0) : (uint64_t(1) << X) - 1;
  g.for_each_word([&](int64_t w, int64_t dj, int64_t dk, uint64_t v) {
    if (!v) return;
    for (int b = 0; b < per_word; ++b)
      if ((v >> (b * X)) & cell_mask) cell(w * per_word + b + 1, (dj >> kShift) + 1, (dk >> kShift) + 1) = 1;
  });
  for (int64_t z = 1; z <= bz; ++z)
    for (int64_t y = 1; y <= by; ++y)
      for (int64_t x = 1; x <= bx; ++x)
        cell(x, y, z) += cell(x - 1, y, z) + cell(x, y - 1, z) + cell(x, y, z - 1) -
                         cell(x - 1, y - 1, z) - cell(x - 1, y, z - 1) - cell(x, y - 1, z - 1) +
                         cell(x - 1, y - 1, z - 1);
}

template BrickIndex::BrickIndex(const OccupancyGrid&);
template BrickIndex::BrickIndex(const SparseGrid&);

// ---- the fast path -----------------------------------------------------------
//
// The box counts and the rays are probe_core.hpp's, over the grid's view:
// the same source the CUDA kernels run.

namespace {

// The box counts are compiled twice, for the baseline x86-64 and with the
// POPCNT instruction, picked at load time (GCC function multiversioning):
// without it every popcount is a libgcc call. Same integer results.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && defined(__linux__)
#define GM_HOT_CLONES __attribute__((target_clones("arch=x86-64-v3", "popcnt", "default")))
#else
#define GM_HOT_CLONES
#endif
#if defined(__GNUC__) && !defined(__clang__)
#define GM_HOT_FLATTEN __attribute__((flatten))
#else
#define GM_HOT_FLATTEN
#endif

template <class View>
GM_HOT_CLONES void probe_boxes(const View& g, const BoxSet& bs, const Frame& f, gm_probes& out,
                               const BrickView* bricks, ProbeStats* st, uint64_t free_body) {
  probe_boxes_core(g, bs, f, out, bricks, st, free_body);
}

// The collision cap of a ScoreFloor, for probe_boxes_core.
struct FloorCap {
  static constexpr bool kActive = true;
  const ScoreFloor* floor;
  uint32_t operator()(uint32_t total, uint32_t occ) const { return floor->cap(total, occ); }
};

template <class View>
GM_HOT_CLONES uint32_t probe_boxes_floored(const View& g, const BoxSet& bs, const Frame& f, gm_probes& out,
                                           const BrickView* bricks, ProbeStats* st, uint64_t free_body,
                                           const ScoreFloor* floor) {
  return probe_boxes_core(g, bs, f, out, bricks, st, free_body, FloorCap{floor});
}

// The same counts through a span template, cloned likewise.
template <class View>
GM_HOT_CLONES bool probe_boxes_spans(const View& g, const TemplateRef& t, const Index3& at, gm_probes& out,
                                     const BrickView* bricks, ProbeStats* st) {
  bool refused;
  probe_boxes_template(g, t, at, out, bricks, st, refused);
  return !refused;
}
template <class View>
GM_HOT_CLONES uint32_t probe_boxes_spans_floored(const View& g, const TemplateRef& t, const Index3& at,
                                                 gm_probes& out, const BrickView* bricks, ProbeStats* st,
                                                 const ScoreFloor* floor, bool& refused) {
  return probe_boxes_template(g, t, at, out, bricks, st, refused, FloorCap{floor});
}
template <class View>
GM_HOT_CLONES uint64_t envelopes_free(const View& g, const ProbeSetup& setup, const Frame& f0,
                                      const BrickView* bricks) {
  uint64_t m = 0;
  for (const ProbeSetup::Envelope& e : setup.envelopes)
    if (!box_has_occupied(g, e.box, setup.leaf, setup.eps, f0, bricks)) m |= uint64_t(1) << e.body;
  return m;
}

// The jaw rays through the view's accessor, cloned likewise and flattened:
// the walk and the surface lookup are compiled into each clone, so that the
// walk's floor is an instruction (SSE4.1 and later), not a library call, and
// the occupancy test is inline.
template <class View>
GM_HOT_CLONES GM_HOT_FLATTEN void probe_rays_fast(const View& view, const SurfaceView& s, const ProbeSetup& setup, const Frame& f,
                                   gm_probes& out, gm_ray* rays, ProbeStats* stats) {
  GridAccessor<View> acc(view);
  const RaySet rs = setup.ray_set();
  if (stats) {
    probe_rays_core(s, view.shape(), rs, f,
                    [&](int32_t i, int32_t j, int32_t k) {
                      ++stats->ray_cells;
                      return acc.occupied(i, j, k);
                    },
                    out, rays);
    stats->surface_lookups += out.hits;
  } else {
    probe_rays_core(s, view.shape(), rs, f, [&](int32_t i, int32_t j, int32_t k) { return acc.occupied(i, j, k); },
                    out, rays);
  }
}

}  // namespace

template <class G>
bool probe_fast(const G& g, const Surface& s, const ProbeSetup& setup, const Frame& f, gm_probes& out, gm_ray* rays,
                const FastProbeOptions& opt) {
  out = gm_probes{};
  const auto view = g.view();
  const BrickView bv = opt.bricks ? opt.bricks->view() : BrickView{};
  const BrickView* bp = opt.bricks ? &bv : nullptr;
  ProbeStats* stats = opt.stats;
  const TemplateRef& tpl = opt.tpl;
  if (stats) ++stats->candidates;
  if (opt.floor && opt.floor->active()) {
    // A template whose late parts are refused leaves the candidate to the
    // solved path.
    bool refused = false;
    uint32_t cap = 0;
    if (tpl) cap = probe_boxes_spans_floored(view, tpl, opt.at, out, bp, stats, opt.floor, refused);
    if (!tpl || refused) cap = probe_boxes_floored(view, setup.boxes, f, out, bp, stats, opt.free_body, opt.floor);
    if (out.collisions >= cap) {
      // Settled: every selected score is +0 whatever the rays (ScoreFloor).
      // The rays are left unwalked, all misses.
      const uint32_t n = setup.rays();
      for (uint32_t r = 0; r < n; ++r) rays[r] = gm_ray{};
      out.rays = n;
      out.ray = n ? rays : nullptr;
      return true;
    }
  } else if (!(tpl && probe_boxes_spans(view, tpl, opt.at, out, bp, stats))) {
    probe_boxes(view, setup.boxes, f, out, bp, stats, opt.free_body);
  }
  if (setup.rays())
    probe_rays_fast(view, opt.surface_hash ? opt.surface_hash->view(s) : surface_view(s), setup, f, out, rays, stats);
  return false;
}

template bool probe_fast<OccupancyGrid>(const OccupancyGrid&, const Surface&, const ProbeSetup&, const Frame&,
                                        gm_probes&, gm_ray*, const FastProbeOptions&);
template bool probe_fast<SparseGrid>(const SparseGrid&, const Surface&, const ProbeSetup&, const Frame&, gm_probes&,
                                     gm_ray*, const FastProbeOptions&);

template <class G>
uint64_t roll_free_body(const G& g, const ProbeSetup& setup, const Frame& f0, const BrickIndex* bricks) {
  if (setup.envelopes.empty()) return 0;
  const BrickView bv = bricks ? bricks->view() : BrickView{};
  return envelopes_free(g.view(), setup, f0, bricks ? &bv : nullptr);
}

template uint64_t roll_free_body<OccupancyGrid>(const OccupancyGrid&, const ProbeSetup&, const Frame&,
                                                const BrickIndex*);
template uint64_t roll_free_body<SparseGrid>(const SparseGrid&, const ProbeSetup&, const Frame&, const BrickIndex*);

}  // namespace graspmap
