// Where the pixel rays of an orthographic camera can first meet a set of
// voxels, found by splatting each voxel once instead of walking every ray
// through the voxels' bounding box. A voxel covers the pixels whose centres
// lie within a square around its projected centre that holds its cube's
// shadow (half a diagonal, sqrt(3)/2 h) with a pixel to spare; each covered
// pixel keeps the least depth at which its ray can enter such a cube (the
// centre's depth less half a diagonal, and a voxel to spare). A pixel no
// voxel covers meets none; the others meet none before their start depth,
// so VoxelScene::cast from that depth returns what a cast from the origin
// returns, after a walk proportional to what lies behind the visible
// surface. The map pictures (plugins/exporters/png.cpp) render this way.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap::io {

struct OrthoCamera {
  Vec3 x, y, z;           // right, down, forward (OpenCV), orthonormal
  Vec3 centre;            // world point at the middle of the picture
  double s = 1;           // metres per pixel
  double far = 1;         // rays start this far before the centre plane
  int width = 0, height = 0;  // pixels
  // Ray origin of pixel (u, v) (u + 0.5, v + 0.5 for a pixel's centre).
  Vec3 origin(double u, double v) const;
  // Pixel coordinates and depth (along z, from the rays' start plane) of p.
  void project(const Vec3& p, double* u, double* v, double* t) const;
};

// Per pixel, row-major, the depth along z from which to cast its ray; +inf
// where the ray meets no voxel. `ijk` holds `count` voxels as i, j, k.
std::vector<double> ortho_start_depths(const OrthoCamera& cam, const int32_t* ijk, size_t count, double leaf);

}  // namespace graspmap::io
