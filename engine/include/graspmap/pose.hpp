// Candidate poses of spec section 3.
#pragma once

#include <array>
#include <cstdint>

#include "graspmap/core/geometry.hpp"

namespace graspmap {

// The frame of roll k (of R) at a surface voxel with centre c and inward
// normal n: o = c - standoff*n, y = n, x = cos(theta_k) t0 + sin(theta_k) t1,
// z = x cross y, with theta_k = k*pi/R.
Frame candidate_frame(const Vec3& centre, const Vec3& n, double standoff, uint32_t k, uint32_t R);

// cos and sin of theta_k = k*pi/R, as std::cos / std::sin give them on the
// host (the CUDA backend uploads these, since device sin/cos round otherwise).
void roll_cos_sin(uint32_t k, uint32_t R, double& c, double& s);

// candidate_frame with theta_k's cosine and sine given: only +, -, *, / and
// sqrt, so host and device compute identical bits.
GM_HD inline Frame candidate_frame_cs(const Vec3& c, const Vec3& n, double standoff, double ct, double st) {
  Frame f;
  f.o = {c.x - standoff * n.x, c.y - standoff * n.y, c.z - standoff * n.z};
  f.y = n;
  // Reference tangent: the world axis with the smallest |component| of n
  // (exact comparison, ties x before y before z), projected and normalised.
  double ax = std::fabs(n.x), ay = std::fabs(n.y), az = std::fabs(n.z);
  Vec3 e{1, 0, 0};
  if (ay < ax && ay <= az)
    e = {0, 1, 0};
  else if (az < ax && az < ay)
    e = {0, 0, 1};
  double en = dot(e, n);
  Vec3 t0 = normalized(Vec3{e.x - en * n.x, e.y - en * n.y, e.z - en * n.z});
  Vec3 t1 = cross(n, t0);
  f.x = {ct * t0.x + st * t1.x, ct * t0.y + st * t1.y, ct * t0.z + st * t1.z};
  f.z = cross(f.x, f.y);
  return f;
}

// The roll angle in degrees, k*180/R.
double roll_degrees(uint32_t k, uint32_t R);

// Unit quaternion [w, x, y, z] (w >= 0) of the rotation with columns x, y, z.
std::array<double, 4> frame_quaternion(const Frame& f);

}  // namespace graspmap
