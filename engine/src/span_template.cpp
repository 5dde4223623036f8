#include "graspmap/span_template.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <thread>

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

// The rows of one box from the slabs' roots, the shortcut for building.
// Along row (j, k), coordinate s at centre i is sigma_s i + beta_s(j, k)
// (sigma_s = a_s.x h), so the real root of face F is the line
// (F - beta_s(0, 0)) / sigma_s + j cj_s + k ck_s, evaluated in doubles with
// an error below `tol` (a few units in the last place of each of its
// magnitudes, with a factor of 4 to spare). The box grown by the margin and
// the box shrunk by it have the same centres on the row, and those are the
// row's template, unless an integer lies within margin / |sigma_s| + tol of
// an extreme root; then, and for a slope below 1e-3 whose slab neither
// clears nor misses the whole row at its two ends, the row is uncertain
// and solved instead (solved_row).
struct RootLines {
  struct Slab {
    bool flat;
    double lo0, hi0, cj, ck, w;   // root lines and window (not flat)
    double sigma, L[2], H[2];     // a flat slab's faces, shrunk [0] and grown [1]
  } slab[3];
  const Frame* fv;
  double h;
  int64_t lo, hi;
  RootLines(const Box& b, const Frame& f, double leaf, double eps, double margin, const IndexRange& r)
      : fv(&f), h(leaf), lo(r.lo[0]), hi(r.hi[0]) {
    const Vec3* axis[3] = {&f.x, &f.y, &f.z};
    const double lo3[3] = {b.lo.x, b.lo.y, b.lo.z}, hi3[3] = {b.hi.x, b.hi.y, b.hi.z};
    const double J = double(std::max(std::abs(r.lo[1]), std::abs(r.hi[1])));
    const double K = double(std::max(std::abs(r.lo[2]), std::abs(r.hi[2])));
    for (int s = 0; s < 3; ++s) {
      Slab& q = slab[s];
      const Vec3& a = *axis[s];
      q.sigma = a.x * h;
      q.flat = std::fabs(a.x) < 1e-3;
      q.L[0] = lo3[s] - (eps - margin);
      q.H[0] = hi3[s] + (eps - margin);
      q.L[1] = lo3[s] - (eps + margin);
      q.H[1] = hi3[s] + (eps + margin);
      if (q.flat) continue;
      const double u = a.x * (0.5 * h - f.o.x), v = a.y * (0.5 * h - f.o.y), t = a.z * (0.5 * h - f.o.z);
      const double b0 = u + v + t, size = std::fabs(u) + std::fabs(v) + std::fabs(t);
      const double inv = 1.0 / q.sigma, F0 = lo3[s] - eps, F1 = hi3[s] + eps;
      const double r0 = (F0 - b0) * inv, r1 = (F1 - b0) * inv;
      q.lo0 = q.sigma > 0 ? r0 : r1;
      q.hi0 = q.sigma > 0 ? r1 : r0;
      q.cj = -(a.y * h) * inv;
      q.ck = -(a.z * h) * inv;
      const double R = std::max(std::fabs(r0), std::fabs(r1)) + J * std::fabs(q.cj) + K * std::fabs(q.ck);
      const double tol = 4e-15 * ((std::max(std::fabs(F0), std::fabs(F1)) + size) / std::fabs(q.sigma) + R + 1);
      q.w = margin / std::fabs(q.sigma) + tol;
    }
  }
  // Row (j, k): its centres as [a, c] (empty: a > c), `certain` false when
  // the row must be solved instead.
  void row(int64_t j, int64_t k, Interval& out, bool& certain) const {
    using probe_detail::floor_i;
    certain = true;
    const double fj = double(j), fk = double(k);
    // Grown [lg, ug] and shrunk [ls, us] extreme roots, clipped half a voxel
    // outside the range (no integer there).
    double lg = double(lo) - 0.5, ls = lg, ug = double(hi) + 0.5, us = ug;
    for (int s = 0; s < 3; ++s) {
      const Slab& q = slab[s];
      if (q.flat) {
        // Nearly constant along the row: its two ends bound it.
        const Vec3* axis[3] = {&fv->x, &fv->y, &fv->z};
        const double qy = voxel_centre(int32_t(j), h), qz = voxel_centre(int32_t(k), h);
        const Vec3& a = *axis[s];
        const double beta = a.x * (0.5 * h - fv->o.x) + a.y * (qy - fv->o.y) + a.z * (qz - fv->o.z);
        const double t0 = q.sigma * double(lo) + beta, t1 = q.sigma * double(hi) + beta;
        const double mn = std::min(t0, t1), mx = std::max(t0, t1);
        if (mx < q.L[1] || mn > q.H[1]) {  // outside the grown box: the row is empty
          out = {1, 0};
          return;
        }
        if (!(mn >= q.L[0] && mx <= q.H[0])) certain = false;
        continue;
      }
      const double x = q.lo0 + fj * q.cj + fk * q.ck, y = q.hi0 + fj * q.cj + fk * q.ck;
      lg = std::max(lg, x - q.w);
      ls = std::max(ls, x + q.w);
      ug = std::min(ug, y + q.w);
      us = std::min(us, y - q.w);
    }
    // The grown box's centres lie in [ceil(lg), floor(ug)]: none there,
    // none within the margin of the box (whatever a flat slab says).
    const int64_t a = -floor_i(-lg), c = floor_i(ug);
    if (a > c) {
      out = {1, 0};
      certain = true;
      return;
    }
    // The shrunk box holds every centre of [ls, us]: the same set when no
    // integer lies in [lg, ls) nor in (us, ug].
    if (!certain || double(a) < ls || double(c) > us) {
      certain = false;
      return;
    }
    out = {a, c};
  }
};

// Whether a relative index range fits SpanRow's int16 offsets, with a
// margin to spare.
bool fits_span_row(const IndexRange& r) {
  for (int a = 0; a < 3; ++a)
    if (r.lo[a] < -32000 || r.hi[a] > 32000) return false;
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
  if (!fits_span_row(r)) return false;
  const RootLines lines(b, fv, h, eps, margin, r);
  rows.clear();
  for (int64_t k = r.lo[2]; k <= r.hi[2]; ++k)
    for (int64_t j = r.lo[1]; j <= r.hi[1]; ++j) {
      Interval q;
      bool certain;
      lines.row(j, k, q, certain);
      if (!certain && !solved_row(b, fv, h, eps, margin, j, k, r.lo[0], r.hi[0], q)) return false;
      if (q.a <= q.c && (q.a <= r.lo[0] || q.c >= r.hi[0])) return false;  // beyond the range (never expected)
      rows.push_back(q);
    }
  return true;
}

}  // namespace

namespace {

// The body's counting order: the jaws first, then the others; returns the
// number of jaws.
uint32_t counting_order(const BoxSet& bs, uint32_t order[kMaxBodyBoxes]) {
  uint32_t n = 0;
  for (uint32_t b = 0; b < bs.nbody; ++b)
    if ((bs.jaws >> b) & 1u) order[n++] = b;
  const uint32_t njaws = n;
  for (uint32_t b = 0; b < bs.nbody; ++b)
    if (!((bs.jaws >> b) & 1u)) order[n++] = b;
  return njaws;
}

// Row (j, k) of a box's rows (box_rows over index range r).
Interval interval_at(const IndexRange& r, const std::vector<Interval>& rows, int64_t j, int64_t k) {
  if (j < r.lo[1] || j > r.hi[1] || k < r.lo[2] || k > r.hi[2]) return Interval{1, 0};
  return rows[size_t((k - r.lo[2]) * (r.hi[1] - r.lo[1] + 1) + (j - r.lo[1]))];
}

// Parts [p0, p1) of the body in `order`, appended to `rows`: part p is box
// order[p]'s rows (br, body: box_rows of each box) less what
// `earlier(j, k, cut)` cuts from row (j, k) (the region and the parts before
// p0) and less the parts [p0, p); each row a few sorted, disjoint, maximal
// intervals, the same whatever order the cuts come in. Fills out's
// parts' `end` (as indices of `rows`), `bricks` and ranges, and with
// `chunks` each part's runs of at most kChunkLayers layers (`chunk_end`).
template <class Earlier>
void append_parts(const BoxSet& bs, const uint32_t* order, uint32_t p0, uint32_t p1, const IndexRange* br,
                  const std::vector<Interval>* body, Earlier&& earlier, std::vector<SpanRow>& rows,
                  SpanTemplate& out, std::vector<SpanTemplate::Chunk>* chunks = nullptr) {
  for (uint32_t p = p0; p < p1; ++p) {
    const uint32_t b = order[p];
    const IndexRange& r = br[b];
    int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    int64_t clo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, chi[3] = {INT64_MIN, INT64_MIN, INT64_MIN};
    auto close_chunk = [&] {
      if (!chunks || clo[2] > chi[2]) return;
      SpanTemplate::Chunk c{uint32_t(rows.size()), {}, {}};
      for (int a = 0; a < 3; ++a) {
        c.lo[a] = int16_t(clo[a]);
        c.hi[a] = int16_t(chi[a]);
        clo[a] = INT64_MAX;
        chi[a] = INT64_MIN;
      }
      chunks->push_back(c);
    };
    for (int64_t k = r.lo[2]; k <= r.hi[2]; ++k) {
      if (clo[2] <= chi[2] && k - clo[2] >= SpanTemplate::kChunkLayers) close_chunk();
      for (int64_t j = r.lo[1]; j <= r.hi[1]; ++j) {
        const Interval q = interval_at(r, body[b], j, k);
        if (q.a > q.c) continue;
        // The pieces of q outside the region and the earlier parts: at most
        // one more per cut, kept sorted and maximal.
        Interval pc[kMaxBodyBoxes + 2];
        uint32_t np = 1;
        pc[0] = q;
        auto cut = [&](const Interval& t) {
          if (t.a > t.c || np == 0) return;
          Interval kept[kMaxBodyBoxes + 2];
          uint32_t nk = 0;
          for (uint32_t x = 0; x < np; ++x) {
            const Interval& u = pc[x];
            if (t.c < u.a || t.a > u.c) {
              kept[nk++] = u;
              continue;
            }
            if (u.a < t.a) kept[nk++] = {u.a, t.a - 1};
            if (t.c < u.c) kept[nk++] = {t.c + 1, u.c};
          }
          np = nk;
          for (uint32_t x = 0; x < nk; ++x) pc[x] = kept[x];
        };
        earlier(j, k, cut);
        for (uint32_t e = p0; e < p && np; ++e) cut(interval_at(br[order[e]], body[order[e]], j, k));
        for (uint32_t x = 0; x < np; ++x) {
          const Interval& s = pc[x];
          rows.push_back({int16_t(j), int16_t(k), int16_t(s.a), int16_t(s.c)});
          lo[0] = std::min(lo[0], s.a);
          hi[0] = std::max(hi[0], s.c);
          lo[1] = std::min(lo[1], j);
          hi[1] = std::max(hi[1], j);
          lo[2] = std::min(lo[2], k);
          hi[2] = std::max(hi[2], k);
          const int64_t at[3] = {s.a, j, k}, to[3] = {s.c, j, k};
          for (int a = 0; a < 3; ++a) {
            clo[a] = std::min(clo[a], at[a]);
            chi[a] = std::max(chi[a], to[a]);
          }
        }
      }
    }
    close_chunk();
    if (chunks) out.part[p].chunk_end = uint32_t(chunks->size());
    out.part[p].end = uint32_t(rows.size());
    // The jaws lie in the material as often as the region does: no brick test.
    out.part[p].bricks = !((bs.jaws >> b) & 1u);
    for (int a = 0; a < 3; ++a) {
      out.part[p].lo[a] = lo[a] <= hi[a] ? int16_t(lo[a]) : int16_t(0);
      out.part[p].hi[a] = lo[a] <= hi[a] ? int16_t(hi[a]) : int16_t(-1);
    }
  }
}

// Voxel 0's centre is (h/2, h/2, h/2): with this origin, centre d minus the
// origin is d h - offset, as centre (v + d) minus the candidate's.
Frame template_frame(double h, const Vec3& x, const Vec3& y, const Vec3& z, const Vec3& offset) {
  return Frame{{0.5 * h + offset.x, 0.5 * h + offset.y, 0.5 * h + offset.z}, x, y, z};
}

// t's late parts, from its pose: the late boxes' rows less t's own rows
// (the region and the early parts, which hold the same centres as their
// boxes) and less the late parts before them; false when a late box has
// a centre within the margin of a face.
bool build_late_parts(SpanTemplate& t) {
  const BoxSet& bs = *t.boxes;
  const double h = bs.leaf, eps = bs.eps;
  const Frame fv = template_frame(h, t.x, t.y, t.z, t.offset);
  uint32_t order[kMaxBodyBoxes];
  counting_order(bs, order);
  IndexRange br[kMaxBodyBoxes];
  thread_local std::vector<Interval> body[kMaxBodyBoxes];
  for (uint32_t p = t.early; p < t.nparts(); ++p)
    if (!box_rows(bs.body[order[p]], fv, h, eps, t.margin, br[order[p]], body[order[p]])) return false;
  // t's rows by row (j, k): a counting sort over their index range.
  thread_local std::vector<uint32_t> first, piece;
  const int64_t j0 = t.rows_lo[1], k0 = t.rows_lo[2], nj = t.rows_hi[1] - j0 + 1, nk = t.rows_hi[2] - k0 + 1;
  const size_t cells = t.rows.empty() ? 0 : size_t(nj * nk);
  first.assign(cells + 1, 0);
  for (const SpanRow& q : t.rows) ++first[size_t((q.dk - k0) * nj + (q.dj - j0)) + 1];
  for (size_t c = 0; c < cells; ++c) first[c + 1] += first[c];
  piece.resize(t.rows.size());
  {
    thread_local std::vector<uint32_t> fill;
    fill.assign(first.begin(), first.end());
    for (uint32_t r = 0; r < t.rows.size(); ++r) {
      const SpanRow& q = t.rows[r];
      piece[fill[size_t((q.dk - k0) * nj + (q.dj - j0))]++] = r;
    }
  }
  // Row (j, k)'s pieces, merged where they touch: the region and the early
  // boxes' union there, at most one interval per box (so the cuts of a late
  // row stay within append_parts' bound).
  thread_local std::vector<Interval> merged;
  auto earlier = [&](int64_t j, int64_t k, auto& cut) {
    if (cells == 0 || j < j0 || j >= j0 + nj || k < k0 || k >= k0 + nk) return;
    const size_t c = size_t((k - k0) * nj + (j - j0));
    if (first[c + 1] - first[c] == 1) {  // the common case: one piece, nothing to merge
      const SpanRow& q = t.rows[piece[first[c]]];
      cut(Interval{q.a, q.c});
      return;
    }
    merged.clear();
    for (uint32_t x = first[c]; x < first[c + 1]; ++x) {
      // Insertion by start: a row holds a few pieces.
      const Interval u{t.rows[piece[x]].a, t.rows[piece[x]].c};
      merged.push_back(u);
      for (size_t y = merged.size() - 1; y > 0 && merged[y - 1].a > u.a; --y) std::swap(merged[y - 1], merged[y]);
    }
    size_t m = 0;
    for (size_t x = 1; x < merged.size(); ++x) {
      if (merged[x].a <= merged[m].c + 1) merged[m].c = std::max(merged[m].c, merged[x].c);
      else merged[++m] = merged[x];
    }
    if (!merged.empty()) merged.resize(m + 1);
    for (const Interval& u : merged) cut(u);
  };
  thread_local std::vector<SpanRow> rows;
  rows.clear();
  t.chunks.clear();
  append_parts(bs, order, t.early, t.nparts(), br, body, earlier, rows, t, &t.chunks);
  t.late_rows.assign(rows.begin(), rows.end());
  return true;
}

}  // namespace

bool build_span_template(const BoxSet& bs, const Vec3& x, const Vec3& y, const Vec3& z, const Vec3& offset,
                         double margin, SpanTemplate& out, bool early_only) {
  const double h = bs.leaf, eps = bs.eps;
  for (const Vec3* a : {&x, &y, &z, &offset})
    if (!std::isfinite(a->x) || !std::isfinite(a->y) || !std::isfinite(a->z)) return false;
  const Frame fv = template_frame(h, x, y, z, offset);
  const uint32_t nb = bs.nbody;
  uint32_t order[kMaxBodyBoxes];
  const uint32_t njaws = counting_order(bs, order);
  const uint32_t built = early_only ? njaws : nb;  // parts built now
  IndexRange rr, br[kMaxBodyBoxes];
  // Scratch kept per thread: a sweep's templates allocate one row array each.
  thread_local std::vector<Interval> reg, body[kMaxBodyBoxes];
  thread_local std::vector<SpanRow> rows;
  if (!box_rows(bs.region, fv, h, eps, margin, rr, reg)) return false;
  for (uint32_t p = 0; p < built; ++p)
    if (!box_rows(bs.body[order[p]], fv, h, eps, margin, br[order[p]], body[order[p]])) return false;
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
  out.early = built;
  out.part.assign(nb, SpanTemplate::Part{});
  // Part p: box order[p] less the region and the parts before it.
  append_parts(bs, order, 0, built, br, body, [&](int64_t j, int64_t k, auto& cut) { cut(interval_at(rr, reg, j, k)); },
               rows, out);
  out.rows.assign(rows.begin(), rows.end());
  for (const SpanRow& q : rows) {
    const int16_t lo[3] = {q.a, q.dj, q.dk}, hi[3] = {q.c, q.dj, q.dk};
    for (int a = 0; a < 3; ++a) {
      out.rows_lo[a] = &q == rows.data() ? lo[a] : std::min(out.rows_lo[a], lo[a]);
      out.rows_hi[a] = &q == rows.data() ? hi[a] : std::max(out.rows_hi[a], hi[a]);
    }
  }
  if (built < nb) {
    // What the late parts need: their boxes' index range, and the pose.
    IndexRange all = box_index_range(bs.body[order[built]], fv, h, eps + margin);
    for (uint32_t p = built + 1; p < nb; ++p) {
      const IndexRange r = box_index_range(bs.body[order[p]], fv, h, eps + margin);
      for (int a = 0; a < 3; ++a) {
        all.lo[a] = std::min(all.lo[a], r.lo[a]);
        all.hi[a] = std::max(all.hi[a], r.hi[a]);
      }
    }
    if (!fits_span_row(all)) return false;
    for (int a = 0; a < 3; ++a) {
      out.late_lo[a] = int16_t(all.lo[a]);
      out.late_hi[a] = int16_t(all.hi[a]);
    }
    out.boxes = &bs;
    out.x = x;
    out.y = y;
    out.z = z;
    out.offset = offset;
    out.margin = margin;
    out.late.v.store(0);
  }
  return true;
}

bool complete_span_template(const SpanTemplate& tc) {
  // The template is never a const object (SpanTemplates owns it): only its
  // late fields are written, by the one thread that wins the state.
  SpanTemplate& t = const_cast<SpanTemplate&>(tc);
  uint8_t s = t.late.v.load(std::memory_order_acquire);
  if (s == 2 || s == 3) return s == 2;
  uint8_t idle = 0;
  if (t.late.v.compare_exchange_strong(idle, 1, std::memory_order_acquire)) {
    const bool ok = build_late_parts(t);
    t.late.v.store(ok ? 2 : 3, std::memory_order_release);
    return ok;
  }
  while ((s = t.late.v.load(std::memory_order_acquire)) == 1) std::this_thread::yield();
  return s == 2;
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
// Two unit vectors equal within the tolerance of a mapped template: a frame
// within it of a template's (mapped) moves every local coordinate the exact
// test combines by under 2e-14 of the gripper's reach plus the standoff
// plus two voxels, while the template's margin is 3e-12 of a larger bound
// (plan), itself far above the test's rounding.
bool near(const Vec3& a, const Vec3& b) {
  constexpr double tol = 1e-14;
  return std::fabs(a.x - b.x) <= tol && std::fabs(a.y - b.y) <= tol && std::fabs(a.z - b.z) <= tol;
}

// The 16 row symmetries, the identity first.
std::array<RowSymmetry, 16> row_symmetries() {
  std::array<RowSymmetry, 16> out;
  for (int q = 0; q < 16; ++q)
    out[size_t(q)] = {int8_t(q & 1 ? -1 : 1), int8_t(q & 2 ? -1 : 1), int8_t(q & 4 ? -1 : 1), bool(q & 8)};
  return out;
}

// Whether the gripper's flip x -> fx x, z -> fz z (in its own frame) maps
// its region onto itself and its body boxes onto one another: then a frame
// flipped so holds the same centres in its boxes, all together.
bool boxes_symmetric(const BoxSet& bs, int fx, int fz) {
  auto flip = [&](const Box& b) {
    Box r = b;
    if (fx < 0) r.lo.x = -b.hi.x, r.hi.x = -b.lo.x;
    if (fz < 0) r.lo.z = -b.hi.z, r.hi.z = -b.lo.z;
    return r;
  };
  auto same = [](const Box& a, const Box& b) {
    return a.lo.x == b.lo.x && a.lo.y == b.lo.y && a.lo.z == b.lo.z && a.hi.x == b.hi.x && a.hi.y == b.hi.y &&
           a.hi.z == b.hi.z;
  };
  if (!same(flip(bs.region), bs.region)) return false;
  uint64_t used = 0;
  for (uint32_t b = 0; b < bs.nbody; ++b) {
    const Box f = flip(bs.body[b]);
    uint32_t m = 0;
    while (m < bs.nbody && (((used >> m) & 1u) || !same(f, bs.body[m]))) ++m;
    if (m == bs.nbody) return false;
    used |= uint64_t(1) << m;
  }
  return true;
}

NormalKey key_of(const Vec3& n) {
  NormalKey k;
  std::memcpy(&k.b[0], &n.x, 8);
  std::memcpy(&k.b[1], &n.y, 8);
  std::memcpy(&k.b[2], &n.z, 8);
  return k;
}

}  // namespace

SpanTemplates::SpanTemplates(const Surface& s, const std::vector<uint32_t>& voxels, const BoxSet& bs,
                             const GridShape& shape, uint32_t rolls, double standoff, uint32_t min_voxels,
                             uint64_t max_rows)
    : rolls_(std::max<uint32_t>(rolls, 1)),
      standoff_(standoff),
      arena_(huge_page_arena(16 * voxels.size() + (size_t(1) << 18))),
      of_voxel_(arena_.get()),
      normal_(arena_.get()),
      use_(arena_.get()),
      built_slot_(arena_.get()),
      tpl_(arena_.get()),
      ok_(arena_.get()) {
  plan(s, voxels, bs, shape, min_voxels, max_rows);
}

namespace {

// The plan's phases. The margin: 1e-12 of a bound on every coordinate the
// exact test combines (a voxel centre or a frame origin anywhere in or near
// the grid, plus the gripper's reach), against the test's rounding, below
// 1e-14 of it.
double template_margin(const BoxSet& bs, const GridShape& shape, double standoff) {
  const double h = bs.leaf;
  double reach = probe_detail::box_reach(bs.region);
  for (uint32_t b = 0; b < bs.nbody; ++b) reach = std::max(reach, probe_detail::box_reach(bs.body[b]));
  const double ext = std::max({std::fabs(double(shape.min.i)), std::fabs(double(shape.min.j)),
                               std::fabs(double(shape.min.k)), std::fabs(double(shape.min.i + shape.nx)),
                               std::fabs(double(shape.min.j + shape.ny)), std::fabs(double(shape.min.k + shape.nz))}) +
                     1;
  return 1e-12 * 3 * (ext * h + 2 * reach + std::fabs(standoff) + h);
}

constexpr uint32_t kNoNormal = UINT32_MAX;

// The distinct normals of the swept voxels (bits), in the order first met,
// with the number of voxels sharing each.
struct NormalCounts {
  std::pmr::vector<uint32_t> count;  // per normal
  std::pmr::vector<Vec3> nrm;        // per normal: what the later phases read, not the surface's far larger array
  std::pmr::vector<uint32_t> nid;    // per swept voxel: its normal's number
  NormalCounts(size_t voxels, std::pmr::memory_resource* mr) : count(mr), nrm(mr), nid(voxels, mr) {}
};

// An open-addressing table of normal numbers (a few allocations per sweep,
// not one per normal). A slot holds a normal's number and 32 bits of its
// hash (most probes end there); the slot of the voxel 16 ahead is
// prefetched, since a table of millions of normals misses the cache on
// nearly every probe.
NormalCounts count_normals(const Surface& s, const std::vector<uint32_t>& voxels, std::pmr::memory_resource* mr) {
  NormalCounts out(voxels.size(), mr);
  std::pmr::vector<uint32_t>& count = out.count;
  std::pmr::vector<Vec3>& nrm = out.nrm;
  count.reserve(voxels.size());  // address space only: pages are touched as used, once
  nrm.reserve(voxels.size());
  size_t cap = 16;
  while (cap < 2 * voxels.size()) cap *= 2;
  struct Slot {
    uint32_t id, tag;
  };
  std::pmr::vector<Slot> slot(cap, Slot{kNoNormal, 0}, mr);
  const NormalHash hash;
  constexpr size_t kAhead = 16;
  for (size_t v = 0; v < voxels.size(); ++v) {
    if (v + kAhead < voxels.size())
      __builtin_prefetch(&slot[hash(key_of(s.normals[voxels[v + kAhead]])) & (cap - 1)]);
    const NormalKey key = key_of(s.normals[voxels[v]]);
    const size_t hv = hash(key);
    const uint32_t tag = uint32_t(uint64_t(hv) >> 32);
    size_t i = hv & (cap - 1);
    while (slot[i].id != kNoNormal && !(slot[i].tag == tag && key_of(nrm[slot[i].id]) == key))
      i = (i + 1) & (cap - 1);
    if (slot[i].id == kNoNormal) {
      slot[i] = {uint32_t(count.size()), tag};
      count.push_back(0);
      nrm.push_back(s.normals[voxels[v]]);
    }
    ++count[slot[i].id];
    out.nid[v] = slot[i].id;
  }
  return out;
}

// Classes of normals equal up to a row symmetry, worked in byc's order (x: a
// position there): rep_at[x], the position of x's class representative (the
// most shared of it, the first met); class_count and group_end at the
// representatives.
struct NormalClasses {
  std::pmr::vector<uint32_t> byc;  // normal numbers, by (the cell's hash, most shared first, number)
  std::pmr::vector<uint32_t> rep_at, class_count, group_end;
  NormalClasses(uint32_t nq, std::pmr::memory_resource* mr)
      : byc(nq, mr), rep_at(nq, mr), class_count(nq, 0, mr), group_end(nq, 0, mr) {}
  // The members of the class represented at rx, in byc's order (rx first):
  // all in rx's group.
  template <class F>
  void for_members(uint32_t rx, F&& f) const {
    for (uint32_t x = rx; x < group_end[rx]; ++x)
      if (rep_at[x] == rx) f(byc[x]);
  }
};

// Keyed by the magnitudes of the components (x, then y and z sorted: what a
// row symmetry keeps), quantised far above the tolerance (two members
// straddle a cell's edge about once in 10^4: they only lose the sharing),
// then checked exactly. A group of equal hashes holds every normal of its
// cells (a collision only adds normals the exact check turns away); a group
// of one normal, the most common, reads nothing else.
NormalClasses group_classes(const NormalCounts& nc, const std::array<RowSymmetry, 16>& syms,
                            std::pmr::memory_resource* mr) {
  const uint32_t nq = uint32_t(nc.count.size());
  const NormalHash hash;
  std::pmr::vector<std::pair<uint64_t, uint64_t>> keyed(nq, mr);
  for (uint32_t q = 0; q < nq; ++q) {
    const Vec3& n = nc.nrm[q];
    const double a = std::fabs(n.x), b = std::fabs(n.y), c = std::fabs(n.z);
    const uint64_t c0 = uint64_t(a * 1e10), c1 = uint64_t(std::min(b, c) * 1e10), c2 = uint64_t(std::max(b, c) * 1e10);
    keyed[q] = {uint64_t(hash(NormalKey{{c0, c1, c2}})), (uint64_t(UINT32_MAX - nc.count[q]) << 32) | q};
  }
  std::sort(keyed.begin(), keyed.end());
  NormalClasses out(nq, mr);
  for (uint32_t q = 0; q < nq; ++q) out.byc[q] = uint32_t(keyed[q].second);
  auto count_at = [&](size_t x) { return uint32_t(UINT32_MAX - uint32_t(keyed[x].second >> 32)); };
  std::pmr::vector<uint32_t> group_reps(mr);
  for (size_t g0 = 0; g0 < nq;) {
    size_t g1 = g0 + 1;
    while (g1 < nq && keyed[g1].first == keyed[g0].first) ++g1;
    group_reps.clear();
    for (size_t x = g0; x < g1; ++x) {
      uint32_t rx = uint32_t(x);
      if (g1 > g0 + 1) {
        const Vec3& n = nc.nrm[out.byc[x]];
        for (size_t gr = 0; gr < group_reps.size() && rx == x; ++gr) {
          const Vec3& nr = nc.nrm[out.byc[group_reps[gr]]];
          for (const RowSymmetry& y : syms)
            if (near(y.apply(nr), n)) {
              rx = group_reps[gr];
              break;
            }
        }
      }
      if (rx == x) {
        group_reps.push_back(rx);
        out.group_end[rx] = uint32_t(g1);
      }
      out.rep_at[x] = rx;
      out.class_count[rx] += count_at(x);
    }
    g0 = g1;
  }
  return out;
}

// The representatives' positions of the classes that get templates: at
// least min_voxels voxels, the most shared first, while their estimated
// rows fit max_rows. Each template's estimate is each box's bounding rows
// (only the representatives' templates are built, so only they count), in
// double: a gripper file's long boxes at a fine leaf would wrap a 64-bit
// count (and per * rolls could wrap to 0).
std::pmr::vector<uint32_t> chosen_classes(const NormalClasses& c, const BoxSet& bs, uint32_t rolls, uint32_t min_voxels,
                                          uint64_t max_rows, std::pmr::memory_resource* mr) {
  std::pmr::vector<uint32_t> classes(mr);
  for (uint32_t x = 0; x < uint32_t(c.rep_at.size()); ++x)
    if (c.rep_at[x] == x && c.class_count[x] >= min_voxels) classes.push_back(x);
  std::sort(classes.begin(), classes.end(), [&](uint32_t a, uint32_t b) {
    return c.class_count[a] > c.class_count[b] || (c.class_count[a] == c.class_count[b] && c.byc[a] < c.byc[b]);
  });
  const double h = bs.leaf;
  auto rows_of = [&](const Box& b) {
    const double d = std::sqrt((b.hi.x - b.lo.x) * (b.hi.x - b.lo.x) + (b.hi.y - b.lo.y) * (b.hi.y - b.lo.y) +
                               (b.hi.z - b.lo.z) * (b.hi.z - b.lo.z)) / h + 3;
    return std::floor(d * d);
  };
  double per = rows_of(bs.region);
  for (uint32_t b = 0; b < bs.nbody; ++b) per += rows_of(bs.body[b]);
  const uint64_t most = per > 0 ? uint64_t(std::floor(double(max_rows) / (per * rolls))) : 0;
  if (classes.size() > most) classes.resize(size_t(most));
  return classes;
}

// The representative's roll whose frame, mirrored by a row symmetry, is
// member normal nm's frame at roll k (k itself, or R - k where the symmetry
// turns the roll round), up to a flip of the gripper's x or z under which
// its boxes are the same set (flip_ok); false when there is none.
bool mapped_roll(const Vec3& nm, const Vec3& nr, uint32_t k, uint32_t rolls, const double* rc, const double* rsn,
                 const std::array<RowSymmetry, 16>& syms, const bool flip_ok[4], uint32_t& kr_out,
                 RowSymmetry& sym_out) {
  const double flips[4][2] = {{1, 1}, {-1, 1}, {1, -1}, {-1, -1}};
  const Frame fm = candidate_frame_cs(Vec3{0, 0, 0}, nm, 0, rc[k], rsn[k]);
  for (size_t q = 0; q < syms.size(); ++q) {
    const RowSymmetry& y = syms[q];
    if (!near(y.apply(nr), nm)) continue;
    for (uint32_t kr : {k, (rolls - k) % rolls}) {
      const Frame fr = candidate_frame_cs(Vec3{0, 0, 0}, nr, 0, rc[kr], rsn[kr]);
      const Vec3 ax = y.apply(fr.x), az = y.apply(fr.z);
      bool found = false;
      for (int f = 0; f < 4 && !found; ++f)
        found = flip_ok[f] && near(y.apply(fr.y), fm.y) &&
                near(Vec3{flips[f][0] * ax.x, flips[f][0] * ax.y, flips[f][0] * ax.z}, fm.x) &&
                near(Vec3{flips[f][1] * az.x, flips[f][1] * az.y, flips[f][1] * az.z}, fm.z);
      if (found) {
        kr_out = kr;
        sym_out = y;
        return true;
      }
    }
  }
  return false;
}

}  // namespace

void SpanTemplates::plan(const Surface& s, const std::vector<uint32_t>& voxels, const BoxSet& bs,
                         const GridShape& shape, uint32_t min_voxels, uint64_t max_rows) {
  // The plan's own arrays, in one arena of huge pages (as the members'),
  // about 110 bytes a voxel at the most.
  const auto scratch = huge_page_arena(112 * voxels.size() + (size_t(1) << 16));
  std::pmr::memory_resource* mr = scratch.get();
  margin_ = template_margin(bs, shape, standoff_);
  const NormalCounts nc = count_normals(s, voxels, mr);
  const uint32_t nq = uint32_t(nc.count.size());
  const std::array<RowSymmetry, 16> syms = row_symmetries();
  const NormalClasses cls = group_classes(nc, syms, mr);
  const std::pmr::vector<uint32_t> classes = chosen_classes(cls, bs, rolls_, min_voxels, max_rows, mr);
  // The normals planned, class by class; every swept voxel's number.
  std::pmr::vector<uint32_t> number(nq, kNone, mr);
  normal_.reserve(nq);
  for (uint32_t rx : classes)
    cls.for_members(rx, [&](uint32_t q) {
      number[q] = uint32_t(normal_.size());
      normal_.push_back(nc.nrm[q]);
    });
  if (normal_.empty()) return;
  of_voxel_.resize(voxels.size());
  for (size_t v = 0; v < voxels.size(); ++v) of_voxel_[v] = number[nc.nid[v]];
  use_.assign(normal_.size() * rolls_, Use{});
  // Built: every roll of each representative.
  for (uint32_t rx : classes)
    for (uint32_t k = 0; k < rolls_; ++k) {
      const uint32_t slot = number[cls.byc[rx]] * rolls_ + k;
      use_[slot].tpl = uint32_t(built_slot_.size());
      built_slot_.push_back(slot);
    }
  tpl_.resize(built_slot_.size());
  ok_.assign(tpl_.size(), 0);
  // Mapped: each other member's roll uses the representative's roll that
  // mapped_roll finds; a roll without one gets no template.
  const bool flip_ok[4] = {true, boxes_symmetric(bs, -1, 1), boxes_symmetric(bs, 1, -1), boxes_symmetric(bs, -1, -1)};
  std::pmr::vector<double> rc(rolls_, mr), rsn(rolls_, mr);  // the rolls' cosines and sines, once (no libm call a frame)
  for (uint32_t k = 0; k < rolls_; ++k) roll_cos_sin(k, rolls_, rc[k], rsn[k]);
  for (uint32_t rx : classes)
    cls.for_members(rx, [&](uint32_t m) {
      const uint32_t r = cls.byc[rx];
      if (m == r) return;
      for (uint32_t k = 0; k < rolls_; ++k) {
        uint32_t kr = 0;
        RowSymmetry y;
        if (mapped_roll(nc.nrm[m], nc.nrm[r], k, rolls_, rc.data(), rsn.data(), syms, flip_ok, kr, y))
          use_[number[m] * rolls_ + k] = {use_[number[r] * rolls_ + kr].tpl, y};
      }
    });
}

void SpanTemplates::build(size_t job, const BoxSet& bs) {
  const uint32_t slot = built_slot_[job];
  const Vec3& n = normal_[slot / rolls_];
  const Frame f = candidate_frame(Vec3{0, 0, 0}, n, 0, slot % rolls_, rolls_);
  const Vec3 offset{-(standoff_ * n.x), -(standoff_ * n.y), -(standoff_ * n.z)};
  ok_[job] = build_span_template(bs, f.x, f.y, f.z, offset, margin_, tpl_[job], true) ? 1 : 0;
  if (!ok_[job]) tpl_[job] = SpanTemplate{};
}

TemplateRef SpanTemplates::find(const Vec3& n, uint32_t k) const {
  const NormalKey key = key_of(n);
  for (size_t q = 0; q < normal_.size(); ++q)
    if (key_of(normal_[q]) == key) return use(q * rolls_ + k);
  return TemplateRef{};
}

size_t SpanTemplates::built() const {
  size_t n = 0;
  for (uint8_t x : ok_) n += x;
  return n;
}

}  // namespace graspmap
