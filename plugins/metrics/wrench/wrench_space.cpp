#include "wrench_space.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace wrench {

namespace wrench_space_internal {

using Vec = std::array<double, 3>;

Vec load(const double* a) { return {a[0], a[1], a[2]}; }
double dot(const Vec& a, const Vec& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec cross(const Vec& a, const Vec& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec axpy(double s, const Vec& a, const Vec& b) { return {b[0] + s * a[0], b[1] + s * a[1], b[2] + s * a[2]}; }

// `d` less its component along unit `n`, normalised; false when too short
// to give a direction (d nearly parallel to n).
bool tangent_of(const Vec& d, const Vec& n, Vec& t) {
  t = axpy(-dot(d, n), n, d);
  const double len = std::sqrt(dot(t, t));
  if (!(len > 1e-6)) return false;
  t = {t[0] / len, t[1] / len, t[2] / len};
  return true;
}

// Qhull's messages go nowhere: a failed hull is a degenerate one (epsilon
// 0), which the caller reports as such.
FILE* quiet_stream() {
  struct Closer {
    void operator()(FILE* f) const {
      if (f) std::fclose(f);
    }
  };
  thread_local std::unique_ptr<FILE, Closer> sink(std::fopen("/dev/null", "w"));
  return sink.get();
}

}  // namespace wrench_space_internal

std::vector<Contact> jaw_contacts(const gm_probes& p) {
  std::vector<Contact> c;
  if (!p.ray) return c;
  for (uint32_t r = 0; r < p.rays; ++r)
    if (p.ray[r].has_normal) c.push_back({r & 1u, p.ray[r].surface_index});
  auto key = [](const Contact& a) { return (uint64_t(a.side) << 32) | a.surface_index; };
  std::sort(c.begin(), c.end(), [&](const Contact& a, const Contact& b) { return key(a) < key(b); });
  c.erase(std::unique(c.begin(), c.end(), [&](const Contact& a, const Contact& b) { return key(a) == key(b); }),
          c.end());
  return c;
}

void cone_wrenches(const std::vector<Contact>& contacts, const gm_contact_geometry& g, const gm_frame& frame,
                   double leaf, const ConeSettings& cone, std::vector<double>& out) {
  using namespace wrench_space_internal;
  const double kTwoPi = 6.283185307179586476925286766559;
  const Vec com = load(g.centre_of_mass);
  for (const Contact& c : contacts) {
    const int32_t* v = g.surface_voxels + 3 * size_t(c.surface_index);
    const Vec p = {(double(v[0]) + 0.5) * leaf, (double(v[1]) + 0.5) * leaf, (double(v[2]) + 0.5) * leaf};
    const Vec n = load(g.surface_normals + 3 * size_t(c.surface_index));
    Vec t1;
    if (!tangent_of(load(frame.z), n, t1)) tangent_of(load(frame.y), n, t1);
    const Vec t2 = cross(n, t1);
    const Vec r = {p[0] - com[0], p[1] - com[1], p[2] - com[2]};
    for (uint32_t e = 0; e < cone.edges; ++e) {
      const double a = kTwoPi * double(e) / double(cone.edges);
      const Vec f = axpy(cone.mu * std::sin(a), t2, axpy(cone.mu * std::cos(a), t1, n));
      const Vec tau = cross(r, f);
      out.insert(out.end(), {f[0], f[1], f[2], tau[0] / cone.torque_scale, tau[1] / cone.torque_scale,
                             tau[2] / cone.torque_scale});
    }
  }
}

double ferrari_canny_epsilon(std::vector<double>& w) {
  using namespace wrench_space_internal;
  constexpr int kDim = 6;
  using Point = std::array<double, kDim>;
  static_assert(sizeof(Point) == kDim * sizeof(double), "points are packed");
  Point* first = reinterpret_cast<Point*>(w.data());
  Point* last = first + w.size() / kDim;
  std::sort(first, last);
  last = std::unique(first, last);
  const int n = int(last - first);
  if (n <= kDim) return 0;  // fewer than 7 points span less than 6 dimensions

  qhT qh_storage;
  qhT* qh = &qh_storage;
  FILE* quiet = quiet_stream();
  qh_zero(qh, quiet);
  char options[] = "qhull Pp";
  const int exit_code = qh_new_qhull(qh, kDim, n, w.data(), False, options, nullptr, quiet);
  double eps = 0;
  if (exit_code == 0) {
    eps = HUGE_VAL;
    facetT* facet;
    FORALLfacets {
      // Unit outward normal, offset: the origin's signed distance to the
      // facet's hyperplane; inside every facet it is negative.
      const double d = facet->offset;
      if (!(d < 0)) {
        eps = 0;
        break;
      }
      eps = std::min(eps, -d);
    }
    if (!std::isfinite(eps)) eps = 0;
  }
  qh_freeqhull(qh, !qh_ALL);
  int cur_long = 0, tot_long = 0;
  qh_memfreeshort(qh, &cur_long, &tot_long);
  return eps;
}

}  // namespace wrench
