#include "graspmap/probes.hpp"

#include <algorithm>
#include <cmath>

namespace graspmap {

bool ProbeTerms::operator==(const ProbeTerms& o) const {
  return region_total == o.region_total && region_occupied == o.region_occupied &&
         collisions == o.collisions && rays == o.rays && hits == o.hits &&
         hits_left == o.hits_left && hits_right == o.hits_right &&
         hits_with_normal == o.hits_with_normal;
}

ProbeTerms terms_of(const gm_probes& p) {
  return {p.region_total, p.region_occupied, p.collisions, p.rays,
          p.hits,         p.hits_left,       p.hits_right, p.hits_with_normal};
}

gm_metric_context ProbeSetup::context() const {
  return {leaf, width, depth, thickness, pairs(), ny, nz};
}

ProbeSetup make_probe_setup(const Gripper& g, double leaf, uint32_t needs) {
  ProbeSetup s;
  s.leaf = leaf;
  s.eps = 1e-6 * leaf;
  s.width = g.width;
  s.depth = g.depth;
  s.thickness = g.thickness;
  s.region = g.region();
  s.body = g.body;
  if (needs & GM_NEEDS_NORMALS) needs |= GM_NEEDS_RAYS;
  s.needs = needs | GM_NEEDS_REGION;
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

double contact_angle_deg(const Vec3& n, const Vec3& u) {
  double c = std::fabs(dot(n, u));
  return std::acos(c < 1.0 ? c : 1.0) * 180.0 / M_PI;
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
  // Centres (i + 1/2) h inside [lo, hi], padded by one for rounding: the
  // exact membership test decides.
  for (int a = 0; a < 3; ++a) {
    r.lo[a] = int64_t(std::floor(lo[a] / h - 0.5)) - 1;
    r.hi[a] = int64_t(std::ceil(hi[a] / h - 0.5)) + 1;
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

void probe_fast(const OccupancyGrid& g, const Surface& s, const ProbeSetup& setup,
                const Frame& f, gm_probes& out, gm_ray* rays) {
  out = gm_probes{};
  const double h = setup.leaf, eps = setup.eps;
  const bool body = (setup.needs & GM_NEEDS_BODY) != 0 && !setup.body.empty();
  // Rows to visit: the union of the boxes' index ranges.
  IndexRange all = box_index_range(setup.region, f, h, eps);
  constexpr size_t kMaxBody = kMaxBodyBoxes;
  IndexRange body_range[kMaxBody];
  const size_t nb = body ? std::min(setup.body.size(), kMaxBody) : 0;
  for (size_t b = 0; b < nb; ++b) {
    body_range[b] = box_index_range(setup.body[b], f, h, eps);
    for (int a = 0; a < 3; ++a) {
      all.lo[a] = std::min(all.lo[a], body_range[b].lo[a]);
      all.hi[a] = std::max(all.hi[a], body_range[b].hi[a]);
    }
  }
  const IndexRange reg = box_index_range(setup.region, f, h, eps);
  struct Span {
    int64_t a, c;
  } iv[kMaxBody];
  for (int64_t k = all.lo[2]; k <= all.hi[2]; ++k)
    for (int64_t j = all.lo[1]; j <= all.hi[1]; ++j) {
      const uint64_t* row = g.row(int32_t(j), int32_t(k));
      int64_t r0 = 1, r1 = 0;
      if (j >= reg.lo[1] && j <= reg.hi[1] && k >= reg.lo[2] && k <= reg.hi[2]) {
        row_interval(setup.region, f, h, eps, int32_t(j), int32_t(k), reg.lo[0], reg.hi[0], r0, r1);
        if (r0 <= r1) {
          out.region_total += uint32_t(r1 - r0 + 1);
          out.region_occupied += uint32_t(g.count_span_in_row(row, r0, r1));
        }
      }
      // Collisions only count occupied voxels: a row, or a box's stretch of
      // it, without any is skipped before its interval is solved (exact, and
      // most of the body hangs in free space).
      if (!body || !row || g.count_span_in_row(row, all.lo[0], all.hi[0]) == 0) continue;
      size_t n = 0;
      for (size_t b = 0; b < nb; ++b) {
        const IndexRange& br = body_range[b];
        if (j < br.lo[1] || j > br.hi[1] || k < br.lo[2] || k > br.hi[2]) continue;
        if (g.count_span_in_row(row, br.lo[0], br.hi[0]) == 0) continue;
        int64_t a, c;
        row_interval(setup.body[b], f, h, eps, int32_t(j), int32_t(k), br.lo[0], br.hi[0], a, c);
        if (a <= c) iv[n++] = {a, c};
      }
      if (n == 0) continue;
      // Union of the body intervals (each voxel once), minus the region's.
      std::sort(iv, iv + n, [](const Span& x, const Span& y) { return x.a < y.a; });
      auto count = [&](int64_t a, int64_t c) {
        if (r0 <= r1) {  // subtract [r0, r1]
          uint64_t m = 0;
          if (a < r0) m += g.count_span_in_row(row, a, std::min(c, r0 - 1));
          if (c > r1) m += g.count_span_in_row(row, std::max(a, r1 + 1), c);
          return m;
        }
        return g.count_span_in_row(row, a, c);
      };
      int64_t ca = iv[0].a, cc = iv[0].c;
      for (size_t q = 1; q < n; ++q) {
        if (iv[q].a <= cc + 1) {
          cc = std::max(cc, iv[q].c);
        } else {
          out.collisions += uint32_t(count(ca, cc));
          ca = iv[q].a;
          cc = iv[q].c;
        }
      }
      out.collisions += uint32_t(count(ca, cc));
    }
  if (setup.rays()) {
    GridAccessor acc(g);
    probe_rays(s, g, setup, f, [&](int32_t i, int32_t j, int32_t k) { return acc.occupied(i, j, k); },
               out, rays);
  }
}

}  // namespace graspmap
