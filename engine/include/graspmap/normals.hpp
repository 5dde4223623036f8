// Inward surface normals (spec section 2).
#pragma once

#include <atomic>
#include <map>
#include <string>
#include <vector>

#include "graspmap/grid.hpp"
#include "graspmap/normal_core.hpp"
#include "graspmap/surface.hpp"

namespace graspmap {

struct NormalParams {
  // Radius in voxels of the ball of neighbours a normal is fitted to
  // (--normal-radius), clamped to [2, 31]. 5 measured best for its cost:
  // 4 loses ~0.4 deg on the test shapes, 6 gains ~0.15 deg for 40% more time
  // and smooths over more of the detail.
  int radius = 5;
  // Polled per voxel: once set, the remaining voxels are skipped (their
  // normals left undefined) and estimate_normals returns early; the caller
  // must then discard the surface (prepare_target throws Interrupted).
  const std::atomic<bool>* cancel = nullptr;
  // When given (one flag per surface voxel), only the voxels flagged 1 get
  // their normal estimated; the others keep the values s.normals holds (an
  // earlier target's, where no changed voxel reaches: influence.hpp).
  const std::vector<uint8_t>* only = nullptr;
};

// The estimator's name as written into every output ("normals.estimator").
const char* normal_estimator_name();

// Its effective parameters, as written into every output ("normals.params").
std::map<std::string, double> normal_estimator_params(const NormalParams& p);

// The effective radius in voxels (p.radius clamped to [2, 31]).
int normal_radius(const NormalParams& p);

// The estimator's tables for radius r (normal_core.hpp), owned; `view`
// points into this object (not copyable).
struct NormalTableData {
  explicit NormalTableData(int r);
  NormalTableData(const NormalTableData&) = delete;
  NormalTableData& operator=(const NormalTableData&) = delete;
  std::vector<uint64_t> ball_mask;
  std::vector<uint16_t> ball_rows;  // the cube rows the ball reaches, ascending
  NormalTables view;
};

// The fixed unit vector given to voxels without a defined normal: (0, 0, 1).
// That is every surface voxel whose ball holds fewer than 3 surface voxels
// (an isolated voxel, a pair) or only collinear ones (a one-voxel line,
// straight or digital, or a ribbon up to 2 voxels wide).
Vec3 undefined_normal();

// Fills s.normals (one unit inward normal per surface voxel, s.voxels being
// the surface of g): the least-squares plane of the surface voxels in the
// ball of p.radius (less those hidden behind interior voxels, then refined on
// a slab about the plane), pointing towards the occupied voxels' centre of
// volume. On a one-voxel sheet, symmetric, the sign is the spec's convention:
// first component with |c| > 1e-9 positive. Deterministic: identical bits
// for any thread count. Allocates a second grid of g's size and layout (the
// surface mask). For either layout (OccupancyGrid, SparseGrid), and through Grid.
template <class G>
void estimate_normals(const G& g, Surface& s, const NormalParams& p);
void estimate_normals(const Grid& g, Surface& s, const NormalParams& p);

}  // namespace graspmap
