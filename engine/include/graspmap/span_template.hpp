// Span templates: the row spans of the posed gripper, kept per orientation.
//
// A candidate's axes depend on its voxel's normal and the roll alone
// (candidate_frame_cs), and its origin is the voxel centre minus
// standoff * n. A voxel grid repeats its normals: a normal is a function of
// the voxel's neighbourhood, so the voxels of one flat face, or of one line
// of a cylinder's side, have the same bits (the satellite at W/8: 193
// normals of 8 voxels or more hold 75 % of its 106,559 surface voxels). For
// such a normal and roll the centres inside each box, relative to the
// voxel's index, are the same set at every voxel, except a centre so close
// to a face that the rounding of the exact test (box_contains) at one
// voxel's coordinates could tip it. A template holds those sets as row
// spans, classified in real arithmetic with a margin (1e-12 of the largest
// coordinate) far above that rounding (below 1e-14 of it): when some centre
// of some box lies within the margin of a face, that orientation gets no
// template and its candidates take the solved path of probe_boxes_core. So
// a templated candidate has the solved path's terms, bit for bit, and its
// boxes cost one popcount per row: no root, no layer set-up.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <memory_resource>
#include <type_traits>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/grid.hpp"
#include "graspmap/huge_page_allocator.hpp"
#include "graspmap/probe_core.hpp"
#include "graspmap/surface.hpp"
#include "graspmap/wide_span_counts.hpp"

namespace graspmap {

// Centres v.i + a .. v.i + c of row (v.j + dj, v.k + dk), for the voxel v
// a candidate stands on.
struct SpanRow {
  int16_t dj, dk, a, c;
};

// A symmetry of the lattice about a voxel that keeps its rows along x: the
// offset (di, dj, dk) goes to (sx di, sy dj', sz dk') with (dj', dk') =
// (dj, dk), or (dk, dj) when `swap`. The 16 of them map a row span to a row
// span, so one template's rows serve the orientations its symmetries make
// of it (TemplateRef).
struct RowSymmetry {
  int8_t sx = 1, sy = 1, sz = 1;
  bool swap = false;
  Vec3 apply(const Vec3& d) const {
    return {sx * d.x, sy * (swap ? d.z : d.y), sz * (swap ? d.y : d.z)};
  }
  SpanRow apply(const SpanRow& r) const {
    const int16_t j = swap ? r.dk : r.dj, k = swap ? r.dj : r.dk;
    return {int16_t(sy * j), int16_t(sz * k), int16_t(sx > 0 ? r.a : -r.c), int16_t(sx > 0 ? r.c : -r.a)};
  }
  // An index range [lo, hi] (i, j, k offsets) mapped: the range of the images.
  void apply(const int16_t lo[3], const int16_t hi[3], int16_t out_lo[3], int16_t out_hi[3]) const {
    const int src[3] = {0, swap ? 2 : 1, swap ? 1 : 2};
    const int8_t sg[3] = {sx, sy, sz};
    for (int a = 0; a < 3; ++a) {
      const int16_t l = lo[src[a]], h = hi[src[a]];
      out_lo[a] = sg[a] > 0 ? l : int16_t(-h);
      out_hi[a] = sg[a] > 0 ? h : int16_t(-l);
    }
  }
};

// The spans of one orientation (normal, roll). rows[0, region_end) are the
// region's; then the body's parts in counting order, the jaws (BoxSet::jaws)
// first: part p is rows [part[p-1].end, part[p].end), the centres of body
// box part_box[p] that lie in no earlier part and not in the region, so
// that every collision is counted once, in whichever order the parts stop.
//
// Late parts: most candidates settle on the region and the jaws, so a
// sweep's templates are built with those alone (`early` parts), and the
// other parts, the large boxes behind the jaws, are added by the first
// candidate that needs them (complete_span_template, once, from any
// thread); their parts' `end` then index late_rows.
struct SpanTemplate {
  // A copyable atomic: 0 late parts to build, 1 being built, 2 built (or
  // none), 3 refused (a centre within the margin of a late box's face).
  struct LateState {
    std::atomic<uint8_t> v{2};
    LateState() = default;
    LateState(const LateState& o) : v(o.v.load()) {}
    LateState& operator=(const LateState& o) {
      v.store(o.v.load());
      return *this;
    }
  };
  std::vector<SpanRow> rows;
  uint32_t region_total = 0;  // centres in the region, inside the grid or not
  uint32_t region_end = 0;
  uint32_t early = 0;  // parts in `rows`; parts [early, nparts()) are late
  // Part p: its rows end at `end`, its chunks (late parts) at `chunk_end`,
  // `bricks`: test the brick index before counting (not the jaws), and its
  // index range. Sized to the gripper's parts (a few), not kMaxBodyBoxes: a
  // sweep allocates hundreds of templates, and fresh pages are dear.
  struct Part {
    uint32_t end = 0, chunk_end = 0;
    int16_t lo[3] = {0, 0, 0}, hi[3] = {-1, -1, -1};
    bool bricks = false;
  };
  std::vector<Part> part;
  uint32_t nparts() const { return uint32_t(part.size()); }
  // The index range of `rows` (the region and the early parts): a candidate
  // whose voxel puts it inside the grid counts them without bounds checks.
  int16_t rows_lo[3] = {0, 0, 0}, rows_hi[3] = {-1, -1, -1};
  // The late parts: an index range holding all of them (their brick
  // pre-test), what builds them, and their rows once built.
  int16_t late_lo[3] = {0, 0, 0}, late_hi[3] = {-1, -1, -1};
  const BoxSet* boxes = nullptr;
  Vec3 x, y, z, offset;
  double margin = 0;
  LateState late;
  std::vector<SpanRow> late_rows;
  // A late part's rows in runs of at most kChunkLayers layers, each with its
  // index range: a run whose range the bricks show empty is skipped (the
  // solved path's per-layer brick test, for the large boxes behind the jaws).
  // Part p >= early holds chunks [part[p - 1].chunk_end, part[p].chunk_end) (from 0 for
  // the first late part); a chunk's `end` indexes late_rows.
  struct Chunk {
    uint32_t end;
    int16_t lo[3], hi[3];
  };
  static constexpr int kChunkLayers = 8;
  std::vector<Chunk> chunks;
};

// Builds the spans of the boxes of `bs` posed with axes (x, y, z) and origin
// voxel centre + `offset`; false when some centre lies within `margin` of a
// face (or an index falls outside int16): no template. With `early_only`,
// the region and the jaws only (the template keeps &bs for the late parts:
// bs must outlive it); else every part.
bool build_span_template(const BoxSet& bs, const Vec3& x, const Vec3& y, const Vec3& z, const Vec3& offset,
                         double margin, SpanTemplate& out, bool early_only = false);

// Builds t's late parts unless they are (thread-safe: one thread builds,
// the others wait); false when they are refused: its candidates that need
// them are solved instead.
bool complete_span_template(const SpanTemplate& t);

// A template as a candidate uses it: its rows mapped by `sym` (the identity
// for the orientation it was built for). Exact for a candidate whose frame
// is sym applied to the template's, up to a flip of the gripper's own x or
// z under which its boxes are the same set, within a tolerance far below
// the template's margin: SpanTemplates::plan checks both.
struct TemplateRef {
  const SpanTemplate* t = nullptr;
  RowSymmetry sym;
  TemplateRef() = default;
  TemplateRef(const SpanTemplate* tp) : t(tp) {}  // NOLINT: a template as built
  TemplateRef(const SpanTemplate* tp, const RowSymmetry& s) : t(tp), sym(s) {}
  explicit operator bool() const { return t != nullptr; }
};

// What a sweep plans with (SpanTemplates::plan): a normal gets templates
// when this many swept voxels share it or a normal a row symmetry maps it
// to (its first build, the region and the
// jaws, costs about two solved candidates, the late parts about eight:
// measured on the satellite, the solids and Cassini at W/8, where lower
// thresholds gained nothing more), and a sweep's templates hold at most
// about this many rows (8 bytes each: 16 MiB).
constexpr uint32_t kTemplateMinVoxels = 8;
constexpr uint64_t kTemplateMaxRows = uint64_t(1) << 21;

// The templates of one sweep: for the normals that at least `min_voxels` of
// its voxels share, counting the voxels of the normals equal to it up to a
// row symmetry (the most shared classes first, while their estimated rows
// fit `max_rows`), one per roll, built for one normal of each class and
// used mapped by the others (the corners of a box, the rim of a cylinder:
// the lattice repeats them mirrored). plan() is serial (about 20 ms for 50,000
// voxels, 0.75 s for Cassini's 2.4 million); build(job) may run
// in parallel over jobs; at() is read-only.
class SpanTemplates {
 public:
  SpanTemplates() = default;  // none: every candidate solved
  // The plan (serial); the templates are then built by build(job).
  SpanTemplates(const Surface& s, const std::vector<uint32_t>& voxels, const BoxSet& bs, const GridShape& shape,
                uint32_t rolls, double standoff, uint32_t min_voxels, uint64_t max_rows);
  SpanTemplates(SpanTemplates&&) = default;
  SpanTemplates& operator=(SpanTemplates&&) = delete;  // would copy the arrays out of the arena
  size_t jobs() const { return tpl_.size(); }
  void build(size_t job, const BoxSet& bs);
  // The template of candidate (voxels[v], roll k), or none.
  TemplateRef at(size_t v, uint32_t k) const {
    const uint32_t n = of_voxel_.empty() ? kNone : of_voxel_[v];
    return n == kNone ? TemplateRef{} : use(size_t(n) * rolls_ + k);
  }
  // The template of normal n (bits) at roll k, or none (a linear search: for statistics).
  TemplateRef find(const Vec3& n, uint32_t k) const;
  size_t normals() const { return normal_.size(); }
  size_t built() const;  // templates usable (not refused for a near-face centre)

 private:
  static constexpr uint32_t kNone = UINT32_MAX;
  void plan(const Surface& s, const std::vector<uint32_t>& voxels, const BoxSet& bs, const GridShape& shape,
            uint32_t min_voxels, uint64_t max_rows);
  uint32_t rolls_ = 1;
  double standoff_ = 0, margin_ = 0;
  // The arrays below live in one arena of huge pages: on a virtual machine
  // a fresh small page costs about 15 us at its first touch, and the plan's
  // arrays took hundreds (docs/performance.md).
  std::unique_ptr<std::pmr::monotonic_buffer_resource> arena_;
  std::pmr::vector<uint32_t> of_voxel_;  // per swept voxel: its normal's number, or kNone
  std::pmr::vector<Vec3> normal_;        // the normals planned, most shared class first
  // Per normal * rolls + roll: which built template it uses, mapped how.
  struct Use {
    uint32_t tpl = kNone;
    RowSymmetry sym;
  };
  std::pmr::vector<Use> use_;
  std::pmr::vector<uint32_t> built_slot_;  // per built template: its normal * rolls + roll
  std::pmr::vector<SpanTemplate> tpl_;     // the built ones (the classes' representatives)
  std::pmr::vector<uint8_t> ok_;
  TemplateRef use(size_t slot) const {
    const Use& u = use_[slot];
    return u.tpl != kNone && ok_[u.tpl] ? TemplateRef{&tpl_[u.tpl], u.sym} : TemplateRef{};
  }
};

// region_total, region_occupied and collisions of a candidate at voxel v
// through its template: probe_boxes_core's terms (with the same cap rule:
// the region first, then the parts until the collisions reach
// cap_of(total, occupied)). Returns the cap (UINT32_MAX without one).
// `refused`: the count needed late parts that were refused; the caller
// solves the candidate instead.
template <class G, class Cap = NoCollisionCap>
GM_HD_INLINE uint32_t probe_boxes_template(const G& g, const TemplateRef& ref, const Index3& v, gm_probes& out,
                                           const BrickView* bricks, ProbeStats* st, bool& refused, Cap cap_of = Cap{}) {
  using Row = typename G::Row;
  using Layer = typename G::Layer;
  const SpanTemplate& t = *ref.t;
  const RowSymmetry& sym = ref.sym;
  const GridShape& sh = g.shape();
  const int64_t gmi = sh.min.i, gnx = sh.nx;
  const int64_t bj = int64_t(v.j) - sh.min.j, bk = int64_t(v.k) - sh.min.k, vi = v.i;
  uint64_t words = 0, rows = 0;
  // The index range [lo, hi] of t (relative to v) mapped by sym: whether it
  // lies in the grid, whether the bricks hold an occupied voxel in it.
  auto in_grid = [&](const int16_t* tlo, const int16_t* thi) GM_LAMBDA_INLINE {
    int16_t lo[3], hi[3];
    sym.apply(tlo, thi, lo, hi);
    return vi + lo[0] >= gmi && vi + hi[0] < gmi + gnx && bj + lo[1] >= 0 && bj + hi[1] < sh.ny &&
           bk + lo[2] >= 0 && bk + hi[2] < sh.nz;
  };
  auto bricks_any = [&](const int16_t* tlo, const int16_t* thi) GM_LAMBDA_INLINE {
    int16_t lo[3], hi[3];
    sym.apply(tlo, thi, lo, hi);
    if (st) ++st->brick_queries;
    return bricks->any(vi + lo[0], vi + hi[0], v.j + lo[1], v.j + hi[1], v.k + lo[2], v.k + hi[2]);
  };
  // Occupied centres of rows [r0, r1) (mapped by sym), stopping once n +
  // `have` reaches `cap`; `inside`: the rows lie in the grid (in_grid of a
  // range holding them).
  auto count = [&](const SpanRow* rs, uint32_t r0, uint32_t r1, uint32_t have, uint32_t cap,
                   bool inside) GM_LAMBDA_INLINE {
    uint32_t n = have;
    if constexpr (std::is_same_v<G, DenseGridView>) {
      if (inside) {
        // Rows straight from the word array: no clamping, no layer lookups.
        // The template's row (dj, dk) is the word offset dj sj + dk sk; its
        // span [a, c] is [x0 + a, x0 + c], or [x0 - c, x0 - a] mirrored.
        const int64_t wpr = g.wpr, layer_words = sh.ny * wpr, x0 = vi - gmi;
        const int64_t wj = sym.sy * wpr, wk = sym.sz * layer_words;
        const int64_t sj = sym.swap ? wk : wj, sk = sym.swap ? wj : wk;
        const uint64_t* at_v = g.words + bk * layer_words + bj * wpr;
        if (!st)
          if (const WideSpanCount wide = wide_span_count()) return wide(rs, r0, r1, at_v, sj, sk, x0, sym.sx < 0, n, cap);
        // One loop per (mirrored, statistics) pair: neither test in the loop.
        auto loop = [&](auto flip_c, auto stats_c) GM_LAMBDA_INLINE {
          constexpr bool kFlip = decltype(flip_c)::value, kStats = decltype(stats_c)::value;
          for (uint32_t r = r0; r < r1; ++r) {
            const SpanRow& s = rs[r];
            const uint64_t* row = at_v + s.dj * sj + s.dk * sk;
            const int64_t a = x0 + (kFlip ? -s.c : s.a), c = x0 + (kFlip ? -s.a : s.c);
            if constexpr (kStats) {
              ++rows;
              words += probe_detail::span_words(0, gnx, a, c);
            }
            n += uint32_t(count_row_bits(row, a, c));
            if (n >= cap) break;
          }
        };
        using T = std::true_type;
        using F = std::false_type;
        if (sym.sx < 0) {
          if (st) loop(T{}, T{});
          else loop(T{}, F{});
        } else {
          if (st) loop(F{}, T{});
          else loop(F{}, F{});
        }
        return n;
      }
    }
    int64_t cur = INT64_MIN;
    bool kok = false;
    Layer layer{};
    for (uint32_t r = r0; r < r1; ++r) {
      const SpanRow s = sym.apply(rs[r]);
      const int64_t dk = bk + s.dk;
      if (dk != cur) {
        cur = dk;
        kok = dk >= 0 && dk < sh.nz;
        if (kok) layer = g.layer_local(dk);
      }
      const int64_t dj = bj + s.dj;
      if (!kok || dj < 0 || dj >= sh.ny) continue;
      const Row row = g.row_in_layer(layer, dj);
      if (st) {
        ++rows;
        words += probe_detail::span_words(gmi, gnx, vi + s.a, vi + s.c);
      }
      n += uint32_t(count_row_span(row, gmi, gnx, vi + s.a, vi + s.c));
      if (n >= cap) break;
    }
    return n;
  };
  const uint32_t total = t.region_total;
  const bool early_inside = in_grid(t.rows_lo, t.rows_hi);
  const uint32_t occ = count(t.rows.data(), 0, t.region_end, 0, UINT32_MAX, early_inside);
  const uint32_t cap = Cap::kActive ? cap_of(total, occ) : UINT32_MAX;
  uint32_t coll = 0;
  refused = false;
  // Parts [p0, p1) of rows rs, from row r0, until the collisions reach cap.
  auto parts = [&](const SpanRow* rs, uint32_t p0, uint32_t p1, uint32_t r0, bool inside) GM_LAMBDA_INLINE {
    for (uint32_t p = p0; p < p1 && coll < cap; r0 = t.part[p++].end) {
      if (t.part[p].bricks && bricks) {
        if (p >= t.early) {
          // A late part: its chunks, each after its own brick test.
          uint32_t c = p > t.early ? t.part[p - 1].chunk_end : 0, row = r0;
          for (; c < t.part[p].chunk_end && coll < cap; row = t.chunks[c++].end)
            if (bricks_any(t.chunks[c].lo, t.chunks[c].hi)) coll = count(rs, row, t.chunks[c].end, coll, cap, inside);
          continue;
        }
        if (!bricks_any(t.part[p].lo, t.part[p].hi)) continue;
      }
      coll = count(rs, r0, t.part[p].end, coll, cap, inside);
    }
  };
  parts(t.rows.data(), 0, t.early, t.region_end, early_inside);
  if (coll < cap && t.early < t.nparts()) {
    // The late parts, unless the bricks show them all empty.
    if (!bricks || bricks_any(t.late_lo, t.late_hi)) {
      if (!complete_span_template(t)) {
        refused = true;
        return cap;
      }
      parts(t.late_rows.data(), t.early, t.nparts(), 0, in_grid(t.late_lo, t.late_hi));
    }
  }
  probe_detail::set_box_terms(out, total, occ, coll);
  if (st) {
    st->rows += rows;
    st->span_words += words;
    ++st->templated;
  }
  return cap;
}

}  // namespace graspmap
