#include "graspmap/score_floor.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "graspmap/scoring.h"

namespace graspmap {

ScoreFloor::ScoreFloor(const std::vector<SelectedMetric>& metrics) {
  if (metrics.empty()) return;
  for (const SelectedMetric& m : metrics) {
    const double* p = m.values.data();
    // Parameter order: gm_thesis_score's (scoring.h).
    switch (m.gpu_formula) {
      case GM_GPU_THESIS_M1: needs_.push_back({true, p[0], p[1]}); break;
      case GM_GPU_THESIS_M2:
      case GM_GPU_THESIS_M4:
      case GM_GPU_THESIS_M5: needs_.push_back({false, 0, p[0]}); break;
      case GM_GPU_THESIS_M3:
      case GM_GPU_THESIS_M6:
      case GM_GPU_THESIS_M7:
        needs_.push_back({true, p[0], p[1]});
        needs_.push_back({false, 0, p[1]});
        break;
      default: needs_.clear(); return;  // a formula the engine does not know
    }
  }
  active_ = true;
  static std::atomic<uint64_t> next_id{1};
  id_ = next_id.fetch_add(1);
}

namespace {

// Whether the part `n` of a score is settled at c collisions: the formula's
// own expression, so the test is exactly the score's.
bool settled(bool m1, double reward, double penalty, uint32_t total, uint32_t occ, uint32_t c) {
  gm_probes t{};
  t.region_total = total;
  t.region_occupied = occ;
  t.collisions = c;
  return m1 ? gm_m1(&t, reward, penalty) == 0.0 : gm_collision_factor(&t, penalty) == 0.0;
}

}  // namespace

uint32_t ScoreFloor::cap(uint32_t total, uint32_t occ) const {
  if (!active_) return kNone;
  // The candidates of one template share region_total and most of their
  // occupied counts: a small per-thread memo of (floor, total, occupied).
  struct Memo {
    uint64_t id = 0;
    uint32_t total = 0, occ = 0, cap = 0;
  };
  thread_local Memo memo[256];
  Memo& m = memo[(total * 0x9E3779B1u ^ occ * 0x85EBCA77u) >> 24];
  if (m.id == id_ && m.total == total && m.occ == occ) return m.cap;
  const uint32_t c = compute_cap(total, occ);
  m = Memo{id_, total, occ, c};
  return c;
}

uint32_t ScoreFloor::compute_cap(uint32_t total, uint32_t occ) const {
  uint32_t cap = 0;
  for (const Need& n : needs_) {
    // Both parts only fall as c grows (every rounding step is monotone), so
    // the settled counts are [c0, inf): estimate c0 in real arithmetic,
    // then step to the exact first one.
    const double want = n.m1 ? n.reward * double(occ) : double(total);
    const double est = n.penalty > 0 ? std::ceil(want / n.penalty) : INFINITY;
    if (!(est < 4e9)) return kNone;  // penalty 0, or beyond any real count
    uint32_t c = uint32_t(std::max(0.0, est));
    while (c > 0 && settled(n.m1, n.reward, n.penalty, total, occ, c - 1)) --c;
    for (int step = 0; step < 64 && !settled(n.m1, n.reward, n.penalty, total, occ, c); ++step) ++c;
    if (!settled(n.m1, n.reward, n.penalty, total, occ, c)) return kNone;
    cap = std::max(cap, c);
  }
  return cap;
}

}  // namespace graspmap
