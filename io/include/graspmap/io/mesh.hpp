// Triangle meshes (OBJ, STL, PLY, OFF, glTF through assimp) and their
// voxelisation (exact triangle-box overlap + generalised winding number).
//
// Occupancy rule (docs/readers.md): voxel (i,j,k) of edge h is occupied when
//  - the surface passes through it: some non-degenerate triangle overlaps the
//    cell [i,i+1) x [j,j+1) x [k,k+1) in cell units u = x / h (double,
//    spec section 1; exact separating-axis test), the "shell", so sheets and
//    foils of zero thickness survive as one-voxel layers; or
//  - its centre is inside: |w| > 0.5, w the generalised winding number of the
//    triangles (made to agree on their orientation first) at the centre
//    (graspmap/io/winding.hpp), judged per 6-connected component of free
//    voxels of a brick the surface touches (voxel by voxel near the 0.5 level)
//    and per brick, or box of bricks, elsewhere; then
//    6-connected inside regions whose mean |w| is below `min_region_winding`
//    (the cavity of a bowl, dish or open box) are dropped, and enclosed
//    pockets the exterior cannot reach are filled. A crack or a hole lowers w
//    only near itself, so a mesh that is not watertight still fills.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/io/reader_options.hpp"

namespace graspmap::io {

struct TriMesh {
  std::vector<Vec3> vertices;                    // metres, after units/scale/transform
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint32_t> material;                // per triangle, index into material_names
  std::vector<std::string> material_names;       // OBJ usemtl names ("" when unnamed)
  std::string format;                            // assimp's importer description
};

// Loads a mesh with assimp (triangulated, identical vertices joined), applies
// the geometry options. Throws std::runtime_error with one line: unreadable
// or unsupported file, no triangles (a points-only PLY is named as a cloud),
// NaN or infinite vertices.
TriMesh load_mesh(const std::string& path, const GeometryOptions& geo);

// Lower and upper corner of the vertices used by triangles.
void mesh_bounds(const TriMesh& m, Vec3& lo, Vec3& hi);

struct VoxelizeStats {
  uint64_t triangles = 0;   // triangles given
  uint64_t degenerate = 0;  // of those, zero area (skipped)
  uint64_t shell = 0;       // voxels the surface passes through
  uint64_t inside = 0;      // further voxels whose centre voted inside
  uint64_t occupied = 0;    // shell + inside
  int64_t nx = 0, ny = 0, nz = 0;  // the working grid (the mesh's cell range)
  uint64_t work_bytes = 0;  // the voxeliser's own memory estimate
  double seconds = 0;       // total; of which:
  double seconds_shell = 0, seconds_winding = 0, seconds_regions = 0;
  uint64_t bricks = 0;            // 64 x 8 x 8 bricks of the working grid
  uint64_t surface_bricks = 0;    // of those, the ones the surface touches (held as bits)
  uint64_t winding_queries = 0;   // winding-number evaluations
  uint64_t flipped_triangles = 0; // triangles turned to agree with their neighbours and face out
  uint64_t refined_components = 0;  // components judged voxel by voxel (w near the threshold)
  uint64_t open_regions = 0;  // inside regions dropped as open (a bowl's or open box's cavity)
  uint64_t open_voxels = 0;   // their voxels
  uint64_t pocket_voxels = 0; // enclosed voxels the vote missed, filled (counted in inside)
};

struct VoxelizeOptions {
  double leaf = 0;
  bool fill = true;            // false: the shell only
  double winding_threshold = 0.5;  // a centre is inside when |w| exceeds it
  double refine_band = 0.15;       // a component whose |w| is this near the threshold is judged per voxel
  double min_region_winding = 0.86;  // an inside region whose mean |w| is lower is dropped as open
  bool want_labels = false;    // per-voxel material labels of shell voxels
  std::string what = "mesh";   // for messages
};

// A shell voxel and the material of the lowest-numbered material among the
// triangles through it.
struct VoxelLabel {
  Index3 voxel;
  uint32_t material;
};

// Voxelises `mesh` and calls `run(min, length)` for each maximal run of
// occupied voxels along x, in spec voxel order (k, j ascending; runs by i).
// Memory follows the surface: 64 x 8 x 8-voxel bricks the surface touches hold
// bits, the others one state each (docs/readers.md). Refuses
// (std::runtime_error, with the estimate) a grid that would not fit in
// memory (require_memory) or leave the OctoMap key range; refuses a mesh whose
// triangles are all degenerate. Multi-threaded (OpenMP), deterministic.
VoxelizeStats voxelize_mesh(const TriMesh& mesh, const VoxelizeOptions& opt,
                            const std::function<void(const Index3& min, uint32_t length)>& run,
                            std::vector<VoxelLabel>* labels = nullptr);

// Exact separating-axis triangle / closed box overlap (Akenine-Moeller), in
// double. Exposed for tests.
bool triangle_box_overlap(const Vec3& box_centre, const Vec3& half, const Vec3& a, const Vec3& b, const Vec3& c);

}  // namespace graspmap::io
