// Which layout holds a target's occupancy: the dense grid (grid.hpp) or the
// sparse bricks (sparse_grid.hpp), chosen against the memory budget before
// anything is allocated, and one handle, Grid, for whichever was built.
// Both layouts give identical maps: every consumer (surface, normals,
// probes, sweep) is one template over the grid type, visited once at its
// entry.
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "graspmap/grid.hpp"
#include "graspmap/sparse_grid.hpp"
#include "graspmap/core/voxel_set.hpp"
#include "graspmap/grid_build.hpp"

namespace graspmap {

enum class GridLayout { Auto, Dense, Sparse };
const char* layout_name(GridLayout l);
// "auto", "dense" or "sparse"; nothing for any other name.
std::optional<GridLayout> layout_from_name(const std::string& name);

// A built grid of either layout.
class Grid {
 public:
  Grid() = default;
  explicit Grid(OccupancyGrid g) : g_(std::move(g)) {}
  explicit Grid(SparseGrid g) : g_(std::move(g)) {}
  GridLayout layout() const { return g_.index() == 0 ? GridLayout::Dense : GridLayout::Sparse; }
  // f(const OccupancyGrid&) or f(const SparseGrid&): the consumers' entry.
  template <class F>
  decltype(auto) visit(F&& f) const {
    return std::visit(std::forward<F>(f), g_);
  }
  const GridShape& shape() const {
    return visit([](const auto& g) -> const GridShape& { return g.shape(); });
  }
  double leaf() const {
    return visit([](const auto& g) { return g.leaf(); });
  }
  uint64_t bytes() const {
    return visit([](const auto& g) { return g.bytes(); });
  }
  uint64_t count_all() const {
    return visit([](const auto& g) { return g.count_all(); });
  }

 private:
  std::variant<OccupancyGrid, SparseGrid> g_;
};

// Both layouts' memory for a voxel set and the one chosen. "need" is the
// layout's peak while the target is prepared and scored: the grid plus the
// larger of the surface mask of the normal estimation (a second grid of the
// same layout) and the probes' brick index.
struct LayoutPlan {
  GridShape shape;
  GridLayout requested = GridLayout::Auto, chosen = GridLayout::Dense;
  uint64_t budget = 0;  // bytes; 0: unknown (everything fits)
  uint64_t bricks = 0;  // occupied 64 x 8 x 8 bricks (0 when not counted)
  bool bricks_counted = false;
  uint64_t dense_grid = 0, sparse_grid = 0;  // the grid alone
  uint64_t dense_need = 0, sparse_need = 0;
  std::vector<bool> brick_flags;  // the occupied bricks, for the sparse build
};

// The refusal of plan_layout: the requested layout (auto: neither) does not
// fit the budget. what() is estimates(): one line with both layouts' needs
// and the budget; a caller adds what its user can change.
class LayoutDoesNotFit : public std::runtime_error {
 public:
  explicit LayoutDoesNotFit(const LayoutPlan& plan);
  GridLayout requested() const { return requested_; }
  const std::string& estimates() const { return estimates_; }

 private:
  GridLayout requested_;
  std::string estimates_;
};

// Plans the grid of `set` with `margin` voxels around it (shape_with_margin):
// auto takes dense when its need fits `budget`, else sparse. Throws
// LayoutDoesNotFit when the requested layout (auto: neither) fits.
LayoutPlan plan_layout(const VoxelSet& set, int32_t margin, GridLayout requested, uint64_t budget);

// Builds the planned layout (consumes plan.brick_flags).
Grid build_layout(const VoxelSet& set, LayoutPlan& plan);

// "sparse (dense 6.1 GiB, sparse 40.2 MiB with 812 bricks; budget 1.00 GiB)".
std::string describe_layout(const LayoutPlan& plan);

}  // namespace graspmap
