#include "graspmap/grid_layout.hpp"

#include <algorithm>
#include <stdexcept>

#include "graspmap/probes.hpp"

namespace graspmap {

const char* layout_name(GridLayout l) {
  switch (l) {
    case GridLayout::Auto: return "auto";
    case GridLayout::Dense: return "dense";
    case GridLayout::Sparse: return "sparse";
  }
  return "?";
}

std::optional<GridLayout> layout_from_name(const std::string& name) {
  for (GridLayout l : {GridLayout::Auto, GridLayout::Dense, GridLayout::Sparse})
    if (name == layout_name(l)) return l;
  return std::nullopt;
}

namespace {

// One flag per 64 x 8 x 8 brick of `s` (SparseGrid's top-table order) that
// some box of the set touches. Boxes lie inside the shape (it was grown
// from their bounds), so no clipping is needed.
std::vector<bool> occupied_bricks(const VoxelSet& set, const GridShape& s) {
  const int64_t bx = s.words_per_row(), by = SparseGrid::bricks_y(s);
  std::vector<bool> f(size_t(SparseGrid::brick_count(s)), false);
  for (const VoxelBox& v : set.boxes) {
    const int64_t i0 = int64_t(v.min.i) - s.min.i, j0 = int64_t(v.min.j) - s.min.j, k0 = int64_t(v.min.k) - s.min.k;
    const int64_t w1 = (i0 + v.size[0] - 1) >> 6, j1 = (j0 + v.size[1] - 1) >> 3, k1 = (k0 + v.size[2] - 1) >> 3;
    for (int64_t bk = k0 >> 3; bk <= k1; ++bk)
      for (int64_t bj = j0 >> 3; bj <= j1; ++bj)
        for (int64_t bw = i0 >> 6; bw <= w1; ++bw) f[size_t(SparseGrid::top_index(bx, by, bw, bj, bk))] = true;
  }
  return f;
}

uint64_t peak(uint64_t grid, uint64_t index) { return grid + std::max(grid, index); }

std::string dims(const GridShape& s) {
  return std::to_string(s.nx) + " x " + std::to_string(s.ny) + " x " + std::to_string(s.nz) + " voxels";
}

std::string budget_text(uint64_t budget) {
  if (!memory_budget_is_set()) return format_bytes(budget) + " (the memory available now)";
  const std::string set_by = memory_budget_set_by();
  return format_bytes(budget) + (set_by.empty() ? "" : " (" + set_by + ")");
}

std::string both_estimates(const LayoutPlan& p) {
  return "the grid of " + dims(p.shape) + " needs " + format_bytes(p.dense_need) + " dense or " +
         (p.bricks_counted ? "" : "at least ") + format_bytes(p.sparse_need) + " sparse" +
         (p.bricks_counted ? " (" + std::to_string(p.bricks) + " bricks of 64x8x8 voxels)" : "") +
         ", grid and surface mask at their peak, but the budget is " + budget_text(p.budget);
}

}  // namespace

LayoutDoesNotFit::LayoutDoesNotFit(const LayoutPlan& plan)
    : std::runtime_error(both_estimates(plan)), requested_(plan.requested), estimates_(both_estimates(plan)) {}

LayoutPlan plan_layout(const VoxelSet& set, int32_t margin, GridLayout requested, uint64_t budget) {
  LayoutPlan p;
  p.shape = checked_shape(set, margin);
  p.requested = requested;
  p.budget = budget;
  const auto fits = [&](uint64_t need) { return budget == 0 || need <= budget; };
  p.dense_grid = p.shape.bytes();
  p.dense_need = peak(p.dense_grid, BrickIndex::bytes_for(p.shape, BrickIndex::kShift));
  // The sparse grid's top table alone: when even twice that cannot fit, the
  // bricks are not counted (their flags would cost 1/32 of the table).
  const uint64_t top = SparseGrid::bytes_for(p.shape, 0);
  const uint64_t sparse_index = BrickIndex::bytes_for(p.shape, BrickIndex::kSparseShiftX);
  if (fits(peak(top, sparse_index))) {
    p.brick_flags = occupied_bricks(set, p.shape);
    p.bricks = uint64_t(std::count(p.brick_flags.begin(), p.brick_flags.end(), true));
    p.bricks_counted = true;
  }
  p.sparse_grid = SparseGrid::bytes_for(p.shape, p.bricks);
  p.sparse_need = peak(p.sparse_grid, sparse_index);
  const bool dense_ok = fits(p.dense_need), sparse_ok = p.bricks_counted && fits(p.sparse_need);
  switch (requested) {
    case GridLayout::Dense:
      if (!dense_ok) throw LayoutDoesNotFit(p);
      p.chosen = GridLayout::Dense;
      break;
    case GridLayout::Sparse:
      if (!sparse_ok) throw LayoutDoesNotFit(p);
      p.chosen = GridLayout::Sparse;
      break;
    case GridLayout::Auto:
      if (!dense_ok && !sparse_ok) throw LayoutDoesNotFit(p);
      p.chosen = dense_ok ? GridLayout::Dense : GridLayout::Sparse;
      break;
  }
  if (p.chosen == GridLayout::Dense) std::vector<bool>().swap(p.brick_flags);
  return p;
}

Grid build_layout(const VoxelSet& set, LayoutPlan& plan) {
  if (plan.chosen == GridLayout::Dense) {
    OccupancyGrid g(set.leaf, plan.shape);
    fill_boxes(g, set);
    return Grid(std::move(g));
  }
  SparseGrid g(set.leaf, plan.shape, plan.brick_flags);
  std::vector<bool>().swap(plan.brick_flags);
  fill_boxes(g, set);
  return Grid(std::move(g));
}

std::string describe_layout(const LayoutPlan& p) {
  return std::string(layout_name(p.chosen)) + (p.requested == GridLayout::Auto ? " (auto)" : "") + ": dense " +
         format_bytes(p.dense_need) + ", sparse " + (p.bricks_counted ? "" : ">= ") + format_bytes(p.sparse_need) +
         (p.bricks_counted ? " with " + std::to_string(p.bricks) + " bricks" : "") + "; budget " +
         budget_text(p.budget);
}

}  // namespace graspmap
