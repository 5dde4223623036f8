#include "graspmap/pose.hpp"

#include <cmath>

namespace graspmap {

void roll_cos_sin(uint32_t k, uint32_t R, double& c, double& s) {
  const double theta = double(k) * M_PI / double(R);
  c = std::cos(theta);
  s = std::sin(theta);
}

Frame candidate_frame(const Vec3& c, const Vec3& n, double standoff, uint32_t k, uint32_t R) {
  double ct, st;
  roll_cos_sin(k, R, ct, st);
  return candidate_frame_cs(c, n, standoff, ct, st);
}

double roll_degrees(uint32_t k, uint32_t R) { return double(k) * 180.0 / double(R); }

std::array<double, 4> frame_quaternion(const Frame& f) {
  // Rotation matrix with columns x, y, z; Shepperd's method picks the
  // numerically largest pivot.
  const double m00 = f.x.x, m10 = f.x.y, m20 = f.x.z;
  const double m01 = f.y.x, m11 = f.y.y, m21 = f.y.z;
  const double m02 = f.z.x, m12 = f.z.y, m22 = f.z.z;
  double tr = m00 + m11 + m22;
  double w, x, y, z;
  if (tr > 0) {
    double s = std::sqrt(tr + 1.0) * 2;
    w = 0.25 * s;
    x = (m21 - m12) / s;
    y = (m02 - m20) / s;
    z = (m10 - m01) / s;
  } else if (m00 > m11 && m00 > m22) {
    double s = std::sqrt(1.0 + m00 - m11 - m22) * 2;
    w = (m21 - m12) / s;
    x = 0.25 * s;
    y = (m01 + m10) / s;
    z = (m02 + m20) / s;
  } else if (m11 > m22) {
    double s = std::sqrt(1.0 + m11 - m00 - m22) * 2;
    w = (m02 - m20) / s;
    x = (m01 + m10) / s;
    y = 0.25 * s;
    z = (m12 + m21) / s;
  } else {
    double s = std::sqrt(1.0 + m22 - m00 - m11) * 2;
    w = (m10 - m01) / s;
    x = (m02 + m20) / s;
    y = (m12 + m21) / s;
    z = 0.25 * s;
  }
  double nq = std::sqrt(w * w + x * x + y * y + z * z);
  w /= nq, x /= nq, y /= nq, z /= nq;
  if (w < 0) w = -w, x = -x, y = -y, z = -z;
  return {w, x, y, z};
}

}  // namespace graspmap
