#include "graspmap/span_template.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "graspmap/pose.hpp"
#include "graspmap/probes.hpp"

namespace graspmap {

namespace {

struct Interval {
  int64_t a, c;
};

// Row (j, k) of box b posed by fv, solved with the exact comparisons: its
// centres inside the box grown by `margin`, as [a, c] (empty: a > c);
// false when one of them lies within `margin` of a face. The grown box's
// interval holds the shrunk box's, and both are intervals: they are the
// same set when its two ends pass the shrunk test.
bool solved_row(const Box& b, const Frame& fv, double h, double eps, double margin, int64_t j, int64_t k,
                int64_t lo, int64_t hi, Interval& out) {
  int64_t a, c;
  row_interval(b, fv, h, eps + margin, int32_t(j), int32_t(k), lo, hi, a, c);
  if (a <= c) {
    const double qy = voxel_centre(int32_t(j), h), qz = voxel_centre(int32_t(k), h);
    if (!box_contains(b, fv, eps - margin, voxel_centre(int32_t(a), h), qy, qz) ||
        !box_contains(b, fv, eps - margin, voxel_centre(int32_t(c), h), qy, qz))
      return false;
  }
  out = {a, c};
  return true;
}

// The same row from the slabs' roots in real arithmetic, the shortcut for
// building: coordinate s along the row is t_s(i) = a_s.x h i + beta_s, and
// the grown and the shrunk box's intervals are the ceilings and floors of
// the extreme roots. `size[s]` bounds the magnitudes beta_s was summed from;
// a root's rounding is then below 2e-15 (size + |faces|) / |a_s.x h| voxels
// (a few units in the last place of each step, with a factor of 4 to
// spare), so unless an extreme root lies that close to an integer the
// integers are exact; otherwise (and for a slope below 1e-3 whose slab
// neither clears nor misses the whole row at its two ends) `certain` is
// false and the row is solved instead.
bool root_row(const double (&ax)[3], const double (&beta)[3], const double (&size)[3], const double (&L)[2][3],
              const double (&H)[2][3], double h, int64_t lo, int64_t hi, Interval& out, bool& certain) {
  certain = true;
  double tol = 0;
  double rl[2] = {double(lo) - 1, double(lo) - 1}, ru[2] = {double(hi) + 1, double(hi) + 1};
  for (int s = 0; s < 3; ++s) {
    const double sigma = ax[s] * h;
    if (std::fabs(ax[s]) < 1e-3) {
      // Nearly constant along the row: its two ends bound it.
      const double t0 = sigma * double(lo) + beta[s], t1 = sigma * double(hi) + beta[s];
      const double mn = std::min(t0, t1), mx = std::max(t0, t1);
      if (mx < L[1][s] || mn > H[1][s]) {  // outside the grown box: the row is empty
        out = {1, 0};
        return true;
      }
      if (!(mn >= L[0][s] && mx <= H[0][s])) {
        certain = false;
        return true;
      }
      continue;
    }
    const double span = std::fabs(sigma) * std::max(std::fabs(double(lo)), std::fabs(double(hi)));
    tol = std::max(tol, 2e-15 * (size[s] + span + std::fabs(L[1][s]) + std::fabs(H[1][s])) / std::fabs(sigma));
    for (int g = 0; g < 2; ++g) {  // 0: shrunk, 1: grown
      const double u = (L[g][s] - beta[s]) / sigma, v = (H[g][s] - beta[s]) / sigma;
      rl[g] = std::max(rl[g], sigma > 0 ? u : v);
      ru[g] = std::min(ru[g], sigma > 0 ? v : u);
    }
  }
  auto near = [&](double x) { return !(std::fabs(x - std::round(x)) > tol); };
  if (!(rl[1] == rl[1] && ru[1] == ru[1]) || near(rl[1]) || near(ru[1])) {
    certain = false;
    return true;
  }
  const int64_t a = int64_t(std::ceil(rl[1])), c = int64_t(std::floor(ru[1]));
  if (a > c) {
    out = {1, 0};
    return true;
  }
  if (near(rl[0]) || near(ru[0]) || int64_t(std::ceil(rl[0])) != a || int64_t(std::floor(ru[0])) != c)
    return false;  // a centre within the margin of a face
  out = {a, c};
  return true;
}

// The relative rows of box b posed by frame fv (whose origin puts voxel 0
// where the candidate's voxel is): per row of the index range of the box
// grown by `margin`, its centres, as an interval; false when one of them
// lies within `margin` of a face (the exact test may go either way at some
// voxel).
bool box_rows(const Box& b, const Frame& fv, double h, double eps, double margin, IndexRange& r,
              std::vector<Interval>& rows) {
  r = box_index_range(b, fv, h, eps + margin);
  r.lo[0] -= 1;
  r.hi[0] += 1;
  for (int a = 0; a < 3; ++a)
    if (r.lo[a] < -32000 || r.hi[a] > 32000) return false;
  const Vec3* axis[3] = {&fv.x, &fv.y, &fv.z};
  double ax[3], L[2][3], H[2][3];
  const double lo3[3] = {b.lo.x, b.lo.y, b.lo.z}, hi3[3] = {b.hi.x, b.hi.y, b.hi.z};
  for (int s = 0; s < 3; ++s) {
    ax[s] = axis[s]->x;
    L[0][s] = lo3[s] - (eps - margin);
    H[0][s] = hi3[s] + (eps - margin);
    L[1][s] = lo3[s] - (eps + margin);
    H[1][s] = hi3[s] + (eps + margin);
  }
  rows.clear();
  for (int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
    for (int64_t j = r.lo[1]; j <= r.hi[1]; ++j) {
      const double qy = voxel_centre(int32_t(j), h), qz = voxel_centre(int32_t(k), h);
      double beta[3], size[3];
      for (int s = 0; s < 3; ++s) {
        const double u = axis[s]->x * (0.5 * h - fv.o.x), v = axis[s]->y * (qy - fv.o.y), w = axis[s]->z * (qz - fv.o.z);
        beta[s] = u + v + w;
        size[s] = std::fabs(u) + std::fabs(v) + std::fabs(w);
      }
      Interval q;
      bool certain;
      if (!root_row(ax, beta, size, L, H, h, r.lo[0], r.hi[0], q, certain)) return false;
      if (!certain && !solved_row(b, fv, h, eps, margin, j, k, r.lo[0], r.hi[0], q)) return false;
      if (q.a <= q.c && (q.a <= r.lo[0] || q.c >= r.hi[0])) return false;  // beyond the range (never expected)
      rows.push_back(q);
    }
  return true;
}

}  // namespace

bool build_span_template(const BoxSet& bs, const Vec3& x, const Vec3& y, const Vec3& z, const Vec3& offset,
                         double margin, SpanTemplate& out) {
  const double h = bs.leaf, eps = bs.eps;
  for (const Vec3* a : {&x, &y, &z, &offset})
    if (!std::isfinite(a->x) || !std::isfinite(a->y) || !std::isfinite(a->z)) return false;
  // Voxel 0's centre is (h/2, h/2, h/2): with this origin, centre d minus
  // the origin is d h - offset, as centre (v + d) minus the candidate's.
  const Frame fv{{0.5 * h + offset.x, 0.5 * h + offset.y, 0.5 * h + offset.z}, x, y, z};
  const uint32_t nb = bs.nbody;
  // Counting order: the jaws first, then the others.
  uint32_t order[kMaxBodyBoxes];
  uint32_t n = 0;
  for (uint32_t b = 0; b < nb; ++b)
    if ((bs.jaws >> b) & 1u) order[n++] = b;
  for (uint32_t b = 0; b < nb; ++b)
    if (!((bs.jaws >> b) & 1u)) order[n++] = b;
  IndexRange rr, br[kMaxBodyBoxes];
  // Scratch kept per thread: a sweep's templates allocate one row array each.
  thread_local std::vector<Interval> reg, body[kMaxBodyBoxes], taken, pieces;
  thread_local std::vector<SpanRow> rows;
  if (!box_rows(bs.region, fv, h, eps, margin, rr, reg)) return false;
  for (uint32_t b = 0; b < nb; ++b)
    if (!box_rows(bs.body[b], fv, h, eps, margin, br[b], body[b])) return false;
  auto interval_at = [](const IndexRange& r, const std::vector<Interval>& rows, int64_t j, int64_t k) {
    if (j < r.lo[1] || j > r.hi[1] || k < r.lo[2] || k > r.hi[2]) return Interval{1, 0};
    return rows[size_t((k - r.lo[2]) * (r.hi[1] - r.lo[1] + 1) + (j - r.lo[1]))];
  };
  out = SpanTemplate{};
  rows.clear();
  for (int64_t k = rr.lo[2]; k <= rr.hi[2]; ++k)
    for (int64_t j = rr.lo[1]; j <= rr.hi[1]; ++j) {
      const Interval q = interval_at(rr, reg, j, k);
      if (q.a > q.c) continue;
      out.region_total += uint32_t(q.c - q.a + 1);
      rows.push_back({int16_t(j), int16_t(k), int16_t(q.a), int16_t(q.c)});
    }
  out.region_end = uint32_t(rows.size());
  out.nparts = nb;
  // Part p: box order[p] less the region and the parts before it (each row
  // a few sorted, disjoint intervals).
  for (uint32_t p = 0; p < nb; ++p) {
    const uint32_t b = order[p];
    const IndexRange& r = br[b];
    int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    for (int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
      for (int64_t j = r.lo[1]; j <= r.hi[1]; ++j) {
        const Interval q = interval_at(r, body[b], j, k);
        if (q.a > q.c) continue;
        taken.clear();
        const Interval g = interval_at(rr, reg, j, k);
        if (g.a <= g.c) taken.push_back(g);
        for (uint32_t e = 0; e < p; ++e) {
          const Interval t = interval_at(br[order[e]], body[order[e]], j, k);
          if (t.a <= t.c) taken.push_back(t);
        }
        std::sort(taken.begin(), taken.end(), [](const Interval& u, const Interval& w) { return u.a < w.a; });
        pieces.clear();
        int64_t from = q.a;
        for (const Interval& t : taken) {
          if (t.c < from) continue;
          if (t.a > q.c) break;
          if (t.a > from) pieces.push_back({from, t.a - 1});
          from = std::max(from, t.c + 1);
        }
        if (from <= q.c) pieces.push_back({from, q.c});
        for (const Interval& s : pieces) {
          rows.push_back({int16_t(j), int16_t(k), int16_t(s.a), int16_t(s.c)});
          lo[0] = std::min(lo[0], s.a);
          hi[0] = std::max(hi[0], s.c);
          lo[1] = std::min(lo[1], j);
          hi[1] = std::max(hi[1], j);
          lo[2] = std::min(lo[2], k);
          hi[2] = std::max(hi[2], k);
        }
      }
    out.part_end[p] = uint32_t(rows.size());
    // The jaws lie in the material as often as the region does: no brick test.
    out.part_bricks[p] = !((bs.jaws >> b) & 1u);
    for (int a = 0; a < 3; ++a) {
      out.part_lo[p][a] = lo[a] <= hi[a] ? int16_t(lo[a]) : int16_t(0);
      out.part_hi[p][a] = lo[a] <= hi[a] ? int16_t(hi[a]) : int16_t(-1);
    }
  }
  out.rows.assign(rows.begin(), rows.end());
  return true;
}

namespace {

struct NormalKey {
  uint64_t b[3];
  bool operator==(const NormalKey& o) const { return b[0] == o.b[0] && b[1] == o.b[1] && b[2] == o.b[2]; }
};
struct NormalHash {
  size_t operator()(const NormalKey& k) const {
    uint64_t x = k.b[0] * 0x9E3779B97F4A7C15ull ^ (k.b[1] + 0x632BE59BD9B4E019ull) * 0xC2B2AE3D27D4EB4Full ^
                 k.b[2] * 0x165667B19E3779F9ull;
    return size_t(x ^ (x >> 29));
  }
};
NormalKey key_of(const Vec3& n) {
  NormalKey k;
  std::memcpy(&k.b[0], &n.x, 8);
  std::memcpy(&k.b[1], &n.y, 8);
  std::memcpy(&k.b[2], &n.z, 8);
  return k;
}

}  // namespace

void SpanTemplates::plan(const Surface& s, const std::vector<uint32_t>& voxels, const BoxSet& bs,
                         const GridShape& shape, uint32_t rolls, double standoff, uint32_t min_voxels,
                         uint64_t max_rows) {
  *this = SpanTemplates{};
  rolls_ = std::max<uint32_t>(rolls, 1);
  standoff_ = standoff;
  const double h = bs.leaf;
  // The margin: 1e-12 of a bound on every coordinate the exact test
  // combines (a voxel centre or a frame origin anywhere in or near the grid,
  // plus the gripper's reach), against the test's rounding, below 1e-14 of it.
  double reach = probe_detail::box_reach(bs.region);
  for (uint32_t b = 0; b < bs.nbody; ++b) reach = std::max(reach, probe_detail::box_reach(bs.body[b]));
  const double ext = std::max({std::fabs(double(shape.min.i)), std::fabs(double(shape.min.j)),
                               std::fabs(double(shape.min.k)), std::fabs(double(shape.min.i + shape.nx)),
                               std::fabs(double(shape.min.j + shape.ny)), std::fabs(double(shape.min.k + shape.nz))}) +
                     1;
  margin_ = 1e-12 * 3 * (ext * h + 2 * reach + std::fabs(standoff) + h);
  // Normals by the number of swept voxels that share them: an open-addressing
  // table of normal numbers (a few allocations per sweep, not one per normal).
  std::vector<uint32_t> count, first;
  std::vector<uint32_t> nid(voxels.size());
  size_t cap = 16;
  while (cap < 2 * voxels.size()) cap *= 2;
  std::vector<uint32_t> slot(cap, kNone);
  const NormalHash hash;
  for (size_t v = 0; v < voxels.size(); ++v) {
    const NormalKey key = key_of(s.normals[voxels[v]]);
    size_t i = hash(key) & (cap - 1);
    while (slot[i] != kNone && !(key_of(s.normals[first[slot[i]]]) == key)) i = (i + 1) & (cap - 1);
    if (slot[i] == kNone) {
      slot[i] = uint32_t(count.size());
      count.push_back(0);
      first.push_back(voxels[v]);
    }
    ++count[slot[i]];
    nid[v] = slot[i];
  }
  std::vector<uint32_t> order;
  for (uint32_t q = 0; q < count.size(); ++q)
    if (count[q] >= min_voxels) order.push_back(q);
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return count[a] > count[b] || (count[a] == count[b] && a < b); });
  // Estimated rows of one template: each box's bounding rows.
  auto rows_of = [&](const Box& b) {
    const double d = std::sqrt((b.hi.x - b.lo.x) * (b.hi.x - b.lo.x) + (b.hi.y - b.lo.y) * (b.hi.y - b.lo.y) +
                               (b.hi.z - b.lo.z) * (b.hi.z - b.lo.z)) / h + 3;
    return uint64_t(d * d);
  };
  uint64_t per = rows_of(bs.region);
  for (uint32_t b = 0; b < bs.nbody; ++b) per += rows_of(bs.body[b]);
  const uint64_t most = per ? max_rows / (per * rolls_) : 0;
  if (order.size() > most) order.resize(size_t(most));
  std::vector<uint32_t> number(count.size(), kNone);
  for (uint32_t q = 0; q < order.size(); ++q) {
    number[order[q]] = q;
    normal_.push_back(s.normals[first[order[q]]]);
  }
  if (order.empty()) return;
  of_voxel_.resize(voxels.size());
  for (size_t v = 0; v < voxels.size(); ++v) of_voxel_[v] = number[nid[v]];
  tpl_.resize(order.size() * rolls_);
  ok_.assign(tpl_.size(), 0);
}

void SpanTemplates::build(size_t job, const BoxSet& bs) {
  const Vec3& n = normal_[job / rolls_];
  const Frame f = candidate_frame(Vec3{0, 0, 0}, n, 0, uint32_t(job % rolls_), rolls_);
  const Vec3 offset{-(standoff_ * n.x), -(standoff_ * n.y), -(standoff_ * n.z)};
  ok_[job] = build_span_template(bs, f.x, f.y, f.z, offset, margin_, tpl_[job]) ? 1 : 0;
  if (!ok_[job]) tpl_[job] = SpanTemplate{};
}

const SpanTemplate* SpanTemplates::find(const Vec3& n, uint32_t k) const {
  const NormalKey key = key_of(n);
  for (size_t q = 0; q < normal_.size(); ++q)
    if (key_of(normal_[q]) == key) return ok_[q * rolls_ + k] ? &tpl_[q * rolls_ + k] : nullptr;
  return nullptr;
}

size_t SpanTemplates::built() const {
  size_t n = 0;
  for (uint8_t x : ok_) n += x;
  return n;
}

}  // namespace graspmap
