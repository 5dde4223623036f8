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

#include <cstdint>
#include <vector>

#include "graspmap/geometry.hpp"
#include "graspmap/grid.hpp"
#include "graspmap/probe_core.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

// Centres v.i + a .. v.i + c of row (v.j + dj, v.k + dk), for the voxel v
// a candidate stands on.
struct SpanRow {
  int16_t dj, dk, a, c;
};

// The spans of one orientation (normal, roll). rows[0, region_end) are the
// region's; then the body's parts in counting order, the jaws (BoxSet::jaws)
// first: part p is rows [part_end[p-1], part_end[p]), the centres of body
// box part_box[p] that lie in no earlier part and not in the region, so
// that every collision is counted once, in whichever order the parts stop.
struct SpanTemplate {
  std::vector<SpanRow> rows;
  uint32_t region_total = 0;  // centres in the region, inside the grid or not
  uint32_t region_end = 0;
  uint32_t nparts = 0;
  uint32_t part_end[kMaxBodyBoxes];
  bool part_bricks[kMaxBodyBoxes];  // test the brick index before counting (not the jaws)
  int16_t part_lo[kMaxBodyBoxes][3], part_hi[kMaxBodyBoxes][3];  // the part's index range
};

// Builds the spans of the boxes of `bs` posed with axes (x, y, z) and origin
// voxel centre + `offset`; false when some centre lies within `margin` of a
// face (or an index falls outside int16): no template.
bool build_span_template(const BoxSet& bs, const Vec3& x, const Vec3& y, const Vec3& z, const Vec3& offset,
                         double margin, SpanTemplate& out);

// What a sweep plans with (SpanTemplates::plan): a normal gets templates
// when this many swept voxels share it (a template costs about what a few
// dozen of its candidates save on the solved path: measured on the
// satellite, W/8 to W/32), and a sweep's templates hold at most about this
// many rows (8 bytes each: 16 MiB).
constexpr uint32_t kTemplateMinVoxels = 24;
constexpr uint64_t kTemplateMaxRows = uint64_t(1) << 21;

// The templates of one sweep: for the normals that at least `min_voxels` of
// its voxels share (most shared first, while their estimated rows fit
// `max_rows`), one per roll. plan() is serial and cheap; build(job) may run
// in parallel over jobs; at() is read-only.
class SpanTemplates {
 public:
  SpanTemplates() = default;
  void plan(const Surface& s, const std::vector<uint32_t>& voxels, const BoxSet& bs, const GridShape& shape,
            uint32_t rolls, double standoff, uint32_t min_voxels, uint64_t max_rows);
  size_t jobs() const { return tpl_.size(); }
  void build(size_t job, const BoxSet& bs);
  // The template of candidate (voxels[v], roll k), or null.
  const SpanTemplate* at(size_t v, uint32_t k) const {
    const uint32_t n = of_voxel_.empty() ? kNone : of_voxel_[v];
    if (n == kNone) return nullptr;
    const size_t j = size_t(n) * rolls_ + k;
    return ok_[j] ? &tpl_[j] : nullptr;
  }
  // The template of normal n (bits) at roll k, or null (a linear search: for statistics).
  const SpanTemplate* find(const Vec3& n, uint32_t k) const;
  size_t normals() const { return normal_.size(); }
  size_t built() const;  // templates usable (not refused for a near-face centre)

 private:
  static constexpr uint32_t kNone = UINT32_MAX;
  uint32_t rolls_ = 1;
  double standoff_ = 0, margin_ = 0;
  std::vector<uint32_t> of_voxel_;      // per swept voxel: its normal's number, or kNone
  std::vector<Vec3> normal_;            // the normals planned, most shared first
  std::vector<SpanTemplate> tpl_;       // normal * rolls + roll
  std::vector<uint8_t> ok_;
};

// region_total, region_occupied and collisions of a candidate at voxel v
// through its template: probe_boxes_core's terms (with the same cap rule:
// the region first, then the parts until the collisions reach
// cap_of(total, occupied)). Returns the cap (UINT32_MAX without one).
template <class G, class Cap = NoCollisionCap>
GM_HD_INLINE uint32_t probe_boxes_template(const G& g, const SpanTemplate& t, const Index3& v, gm_probes& out,
                                           const BrickView* bricks, ProbeStats* st, Cap cap_of = Cap{}) {
  using Row = typename G::Row;
  using Layer = typename G::Layer;
  const GridShape& sh = g.shape();
  const int64_t gmi = sh.min.i, gnx = sh.nx;
  const int64_t bj = int64_t(v.j) - sh.min.j, bk = int64_t(v.k) - sh.min.k, vi = v.i;
  uint64_t words = 0, rows = 0;
  // Occupied centres of rows [r0, r1), stopping once n + `have` reaches `cap`.
  auto count = [&](uint32_t r0, uint32_t r1, uint32_t have, uint32_t cap) GM_LAMBDA_INLINE {
    uint32_t n = have;
    int64_t cur = INT64_MIN;
    bool kok = false;
    Layer layer{};
    for (uint32_t r = r0; r < r1; ++r) {
      const SpanRow& s = t.rows[r];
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
  const uint32_t occ = count(0, t.region_end, 0, UINT32_MAX);
  const uint32_t cap = Cap::kActive ? cap_of(total, occ) : UINT32_MAX;
  uint32_t coll = 0;
  uint32_t r0 = t.region_end;
  for (uint32_t p = 0; p < t.nparts && coll < cap; r0 = t.part_end[p++]) {
    if (t.part_bricks[p] && bricks) {
      const int16_t* lo = t.part_lo[p];
      const int16_t* hi = t.part_hi[p];
      if (st) ++st->brick_queries;
      if (!bricks->any(vi + lo[0], vi + hi[0], v.j + lo[1], v.j + hi[1], v.k + lo[2], v.k + hi[2])) continue;
    }
    coll = count(r0, t.part_end[p], coll, cap);
  }
  out.region_total = total;
  out.region_occupied = occ;
  out.collisions = coll;
  if (st) {
    st->rows += rows;
    st->span_words += words;
    ++st->templated;
  }
  return cap;
}

}  // namespace graspmap
