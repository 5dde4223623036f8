// Built-in targets generated in code: a few analytic solids, unions of them
// with placement, and their voxelisation at any leaf size. They let `graspmap
// plan` run with no input file and give benchmarks shapes of stated sizes.
//
// Membership is decided at voxel centres ((i+1/2)h, (j+1/2)h, (k+1/2)h) in
// double (spec section 1); solids are closed (a centre on the boundary is
// inside). Everything is single-threaded and deterministic.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "graspmap/core/geometry.hpp"
#include "graspmap/core/voxel_set.hpp"

namespace graspmap::io {

// Where a solid sits: its local axes x, y, z (orthonormal, right-handed)
// expressed in the world, and its local origin. World point p has local
// coordinates (x.(p-o), y.(p-o), z.(p-o)).
struct Pose {
  Vec3 origin;
  Vec3 x{1, 0, 0}, y{0, 1, 0}, z{0, 0, 1};
};

// A frame whose local z is the world direction `axis` (need not be unit).
// World axes get exact frames (no rounding), so axis-aligned parts stay exact.
Pose pose_along(Vec3 origin, Vec3 axis);

enum class SolidKind { Box, Cylinder, Tube, Sphere, Dish, FrustumShell, Horn };

// One primitive in its local frame; see the make_* functions for the meaning
// of a, b, c, d per kind.
struct Solid {
  SolidKind kind = SolidKind::Box;
  double a = 0, b = 0, c = 0, d = 0;
  Pose pose;
};

// Solid box of edge lengths size.x/y/z, centred at the local origin.
Solid make_box(Vec3 size, Pose pose = {});
// Axis-aligned world box [lo, hi].
Solid box_between(Vec3 lo, Vec3 hi);
// Solid cylinder of `radius` along local z, z in [-length/2, length/2].
Solid make_cylinder(double radius, double length, Pose pose = {});
// Solid cylinder of `radius` from world point a to world point b.
Solid cylinder_between(Vec3 a, Vec3 b, double radius);
// Annulus (thick-walled tube): r_in <= rho <= r_out, z in [-length/2, length/2].
Solid make_tube(double r_in, double r_out, double length, Pose pose = {});
// Solid ball of `radius` centred at the local origin.
Solid make_sphere(double radius, Pose pose = {});
// Parabolic dish: the shell of `thickness` (measured along the normal, first
// order) centred on z = rho^2 / (4 f), rho <= aperture_radius; vertex at the
// local origin, opening towards +z.
Solid make_dish(double aperture_radius, double focal_length, double thickness, Pose pose = {});
// Cone frustum shell: wall of `thickness` (along the normal) centred on the
// cone of radius r0 at z = 0 and r1 at z = length; open at both ends.
Solid make_frustum_shell(double r0, double r1, double length, double thickness, Pose pose = {});

// Solid horn along local z: z in [0, length], radius r(z) = r_tip +
// (r_base - r_tip) (1 - z / length)^2, r_base at z = 0, r_tip at z = length
// (a parabola whose vertex is the tip: flat there, steepest at the base).
Solid make_horn(double r_base, double r_tip, double length, Pose pose = {});

// Closed membership of world point p.
bool contains(const Solid& s, Vec3 p);

// Conservative world bounding box of a solid.
struct Aabb {
  Vec3 lo, hi;
};
Aabb bounds_of(const Solid& s);

struct Part {
  std::string name;
  Solid solid;
};

// A union of placed solids.
struct Shape {
  std::string name;         // e.g. "satellite"
  std::string description;  // one line, for provenance
  std::vector<Part> parts;
};

bool contains(const Shape& shape, Vec3 p);

// Voxel centres the voxeliser will test: the sum of the parts' bounding
// ranges in voxels. Also the guard's estimate of the work.
double voxelize_work(const Shape& shape, double leaf);

// Refuses (std::invalid_argument, one line with the estimate) a leaf that is
// not finite and > 0, a shape whose index range along an axis exceeds ~2e9
// voxels or the 32-bit index range, or one that would test more than 1e10
// centres.
void check_leaf(const Shape& shape, double leaf);

// Calls `row(min, length)` for every maximal run of occupied voxels along x,
// in the spec's voxel order (ascending k, j, then i). Checks the leaf first.
void voxelize_runs(const Shape& shape, double leaf,
                   const std::function<void(const Index3& min, uint32_t length)>& row);

// The same runs as VoxelBox {length, 1, 1}, leaf set, info["shape"] set.
VoxelSet voxelize(const Shape& shape, double leaf);

// The procedural satellite (see docs/targets.md for its parts).
Shape satellite();

// A long thin boom along +x with a wide thin solar array at its end: a
// target whose bounding box (length x span x height) is almost all empty.
Shape boom_array(double length, double span, double height);

// The thesis's adversarial pyramid (chapter 6; docs/targets.md): a 0.5 m
// horn along +z, diameter 0.2 m at its base (z = 0) to 0.02 m at its tip.
Shape pyramid();

// Parses a source string: "builtin:satellite", "builtin:pyramid", "builtin:box[:AxBxC]",
// "builtin:cylinder[:R:L]", "builtin:sphere[:R]", "builtin:boom-array[:L:W:H]"
// (metres). Throws std::invalid_argument with one line listing the accepted
// forms.
Shape builtin_shape(const std::string& source);

// The accepted forms, for error messages and help text.
const char* builtin_forms();

}  // namespace graspmap::io
