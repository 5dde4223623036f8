#include "graspmap/io/ortho_starts.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace graspmap::io {

Vec3 OrthoCamera::origin(double u, double v) const {
  return centre + ((u - width / 2.0) * s) * x + ((v - height / 2.0) * s) * y - far * z;
}

void OrthoCamera::project(const Vec3& p, double* u, double* v, double* t) const {
  Vec3 d = p - centre;
  *u = dot(d, x) / s + width / 2.0;
  *v = dot(d, y) / s + height / 2.0;
  *t = dot(d, z) + far;
}

std::vector<double> ortho_start_depths(const OrthoCamera& cam, const int32_t* ijk, size_t count, double leaf) {
  const size_t w = size_t(std::max(cam.width, 0)), h = size_t(std::max(cam.height, 0));
  std::vector<double> start(w * h, std::numeric_limits<double>::infinity());
  // 0.87 > sqrt(3)/2: the cube's shadow and its nearest point, with rounding to spare.
  const double radius = 0.87 * leaf / cam.s + 1, before = 0.87 * leaf + leaf;
  for (size_t n = 0; n < count; ++n) {
    const Vec3 p{(ijk[3 * n] + 0.5) * leaf, (ijk[3 * n + 1] + 0.5) * leaf, (ijk[3 * n + 2] + 0.5) * leaf};
    double u, v, t;
    cam.project(p, &u, &v, &t);
    // Pixels x with x + 0.5 in [u - radius, u + radius], clipped to the picture.
    const double x0 = std::max(0.0, std::ceil(u - radius - 0.5)), x1 = std::min(double(w) - 1, std::floor(u + radius - 0.5));
    const double y0 = std::max(0.0, std::ceil(v - radius - 0.5)), y1 = std::min(double(h) - 1, std::floor(v + radius - 0.5));
    if (!(x0 <= x1 && y0 <= y1)) continue;
    const double depth = t - before;
    for (size_t y = size_t(y0); y <= size_t(y1); ++y) {
      double* row = &start[y * w];
      for (size_t x = size_t(x0); x <= size_t(x1); ++x) row[x] = std::min(row[x], depth);
    }
  }
  return start;
}

}  // namespace graspmap::io
