// What the voxeliser's phases share (voxelize.cpp runs them in order):
//
//   shell       voxelize_shell.cpp     the bricks the surface touches, then every cell a triangle overlaps
//   orient      voxelize_orient.cpp    the triangles turned to agree on which side is out (Embree rays)
//   classify    voxelize_classify.cpp  inside or outside by the winding number: surface bricks by
//                                      component, the other bricks in boxes
//   regions     voxelize_regions.cpp   open inside regions dropped, enclosed pockets filled
//   runs        voxelize_runs.cpp      the occupied voxels as runs in spec order, the shell's labels
//
// Work happens in cell units u = x / h (double), so floor(u) is the spec's
// cell of a point. The mesh's cell range is cut into bricks of 64 (x) x 8 (y)
// x 8 (z) voxels, the sparse grid's: one brick row is one 64-bit word, word
// (dk % 8) * 8 + (dj % 8) of its brick. Only the bricks the surface touches
// hold bits (a shell mask and an inside mask, 1 KiB); every other brick is one
// state in a table of 4 bytes per brick, inside or outside as a whole, so the
// memory follows the surface, not the bounding box.
#pragma once

#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/io/mesh.hpp"
#include "graspmap/io/winding.hpp"

namespace graspmap::io::voxelize_internal {

constexpr uint32_t kOutside = 0, kInside = 1, kFirstSlot = 2;  // brick states; >= 2: slot + 2
constexpr int kWords = 64;                                       // words (rows) of a brick

// The bricks of the mesh's cell range.
struct Bricks {
  int64_t n[3] = {0, 0, 0};
  int64_t bx = 0, by = 0, bz = 0;
  uint64_t count = 0;
  std::vector<uint32_t> top;            // per brick: kOutside, kInside or slot + kFirstSlot
  std::vector<uint64_t> shell, inside;  // 64 words per slot
  std::vector<uint64_t> slot_brick;     // the brick of each slot

  void coords(uint64_t b, int64_t& bw, int64_t& bj, int64_t& bk) const {
    bw = int64_t(b % uint64_t(bx));
    bj = int64_t((b / uint64_t(bx)) % uint64_t(by));
    bk = int64_t(b / uint64_t(bx * by));
  }
  uint64_t id(int64_t bw, int64_t bj, int64_t bk) const { return uint64_t((bk * by + bj) * bx + bw); }
  // The voxels of brick b that lie inside the grid.
  void valid(uint64_t b, uint64_t* out) const {
    int64_t bw, bj, bk;
    coords(b, bw, bj, bk);
    const uint64_t xm = (bw == bx - 1 && (n[0] & 63)) ? (uint64_t(1) << (n[0] & 63)) - 1 : ~uint64_t(0);
    for (int r = 0; r < kWords; ++r) {
      const int64_t j = bj * 8 + (r & 7), k = bk * 8 + (r >> 3);
      out[r] = (j < n[1] && k < n[2]) ? xm : 0;
    }
  }
  // Voxels of brick b on the grid's border (what the exterior starts from).
  void border(uint64_t b, uint64_t* out) const {
    int64_t bw, bj, bk;
    coords(b, bw, bj, bk);
    valid(b, out);
    uint64_t xb = 0;
    if (bw == 0) xb |= 1;
    if (bw == (n[0] - 1) >> 6) xb |= uint64_t(1) << ((n[0] - 1) & 63);
    for (int r = 0; r < kWords; ++r) {
      const int64_t j = bj * 8 + (r & 7), k = bk * 8 + (r >> 3);
      if (!(j == 0 || k == 0 || j == n[1] - 1 || k == n[2] - 1)) out[r] &= xb;
    }
  }
  // Centre of voxel bit `bit` of word r of brick b, in cell units from the grid's low corner.
  Vec3 centre(uint64_t b, int r, int bit) const {
    int64_t bw, bj, bk;
    coords(b, bw, bj, bk);
    return {double(bw * 64 + bit) + 0.5, double(bj * 8 + (r & 7)) + 0.5, double(bk * 8 + (r >> 3)) + 0.5};
  }
};

// The mesh in cell units and its grid, what every phase reads.
struct CellMesh {
  const TriMesh& mesh;
  std::vector<Vec3> u;         // vertices in cell units
  std::vector<uint32_t> good;  // the non-degenerate triangles
  int64_t L[3] = {0, 0, 0};    // the grid's lowest cell
};

// |w| of the oriented triangles, and the rule that judges it: a centre is
// inside when |w| exceeds `threshold` (a closed part whose triangles all face
// inwards, left so by the vote where it is nested in another, is solid too).
struct Winding {
  const WindingNumber& wn;
  double threshold, band;
  double operator()(const Vec3& q) const { return std::fabs(wn(q)); }
};

// Per thread: (linear voxel index, material) of each shell voxel.
using ShellLabels = std::vector<std::vector<std::pair<uint64_t, uint32_t>>>;
using RunSink = std::function<void(const Index3&, uint32_t)>;

// ---- brick masks (voxelize_bricks.cpp) ----
// Splits the 64-word mask m into its 6-connected components (within the
// brick), in the order of their first voxel (word, then bit); appends each
// as 64 words to `out` and returns how many.
size_t components(const uint64_t* m, std::vector<uint64_t>& out);
// The components of brick b's free voxels in `m` (mask kind 2), or, for a
// brick wholly free (kind 1), its valid voxels as one component; `out` is
// cleared first. m is overwritten for kind 1.
void brick_components(const Bricks& g, uint64_t b, int kind, uint64_t* m, std::vector<uint64_t>& out);
uint64_t popcount(const uint64_t* m);
// The voxel of component m nearest its centroid (the first in scan order on
// a tie): a sample of the component that a corner of the brick would bias.
void central_voxel(const uint64_t* m, int& r_out, int& bit_out);
// First and last voxel of a component.
void end_voxels(const uint64_t* m, int& r0, int& b0, int& r1, int& b1);

// ---- phases ----
// Marks the bricks the surface touches and gives each a slot; returns how many.
uint64_t mark_surface_bricks(const CellMesh& cm, Bricks& g);
// Sets the shell bit of every cell a triangle overlaps (and, with labels,
// records its material); returns the shell's voxel count.
uint64_t rasterise_shell(const CellMesh& cm, Bricks& g, ShellLabels& labels, const std::string& what);
// corners: 3 per triangle, in cell units from the grid's low corner; flipped
// in place where needed. Returns how many triangles were flipped.
uint64_t orient(std::vector<Vec3>& corners, const std::string& what);
// Fills g.inside and the states of the bricks the surface does not touch.
void classify(Bricks& g, const Winding& w, VoxelizeStats& st);
// Drops the inside regions whose mean |w| is below `min_region_winding`.
void drop_open_regions(Bricks& g, const Winding& w, double min_region_winding, VoxelizeStats& st);
// Makes the free voxels the exterior cannot reach inside; returns how many.
uint64_t fill_enclosed_pockets(Bricks& g);
// Inside voxels (beyond the shell).
uint64_t count_inside(const Bricks& g);
// Calls run(min, length) for each maximal run of occupied voxels along x, in spec order.
void emit_runs(const Bricks& g, const int64_t L[3], const RunSink& run);
// The shell voxels' labels, one per voxel (the lowest material), in spec order.
void collect_labels(ShellLabels& labels, const Bricks& g, const int64_t L[3], std::vector<VoxelLabel>& out);

}  // namespace graspmap::io::voxelize_internal
