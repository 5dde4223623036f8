// Candidate poses of spec section 3.
#pragma once

#include <array>
#include <cstdint>

#include "graspmap/geometry.hpp"

namespace graspmap {

// The frame of roll k (of R) at a surface voxel with centre c and inward
// normal n: o = c - standoff*n, y = n, x = cos(theta_k) t0 + sin(theta_k) t1,
// z = x cross y, with theta_k = k*pi/R.
Frame candidate_frame(const Vec3& centre, const Vec3& n, double standoff, uint32_t k, uint32_t R);

// The roll angle in degrees, k*180/R.
double roll_degrees(uint32_t k, uint32_t R);

// Unit quaternion [w, x, y, z] (w >= 0) of the rotation with columns x, y, z.
std::array<double, 4> frame_quaternion(const Frame& f);

}  // namespace graspmap
