#include "wrench_space.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numeric>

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

constexpr int kDim = 6;
using Point = std::array<double, kDim>;
static_assert(sizeof(Point) == kDim * sizeof(double), "points are packed");

// Sorts [first, last) lexicographically and moves exact duplicates past the
// returned end.
Point* sort_unique(Point* first, Point* last) {
  std::sort(first, last);
  return std::unique(first, last);
}

// Builds Qhull's hull of `n` points of dimension `dim` (packed in `coords`,
// which Qhull reads in place) and hands it to `read`; false when Qhull fails
// (the points span less than `dim` dimensions, or within its precision).
template <class Read>
bool with_hull(int dim, int n, double* coords, Read read) {
  qhT qh_storage;
  qhT* qh = &qh_storage;
  FILE* quiet = quiet_stream();
  qh_zero(qh, quiet);
  char options[] = "qhull Pp";
  const int exit_code = qh_new_qhull(qh, dim, n, coords, False, options, nullptr, quiet);
  if (exit_code == 0) read(qh);
  qh_freeqhull(qh, !qh_ALL);
  int cur_long = 0, tot_long = 0;
  qh_memfreeshort(qh, &cur_long, &tot_long);
  return exit_code == 0;
}

// The smallest distance from the origin to a facet's hyperplane; 0 when the
// origin is outside the hull or on its boundary.
double epsilon_of(qhT* qh) {
  double eps = HUGE_VAL;
  facetT* facet;
  FORALLfacets {
    // Unit outward normal, offset: the origin's signed distance to the
    // facet's hyperplane; inside every facet it is negative.
    const double d = facet->offset;
    if (!(d < 0)) return 0;
    eps = std::min(eps, -d);
  }
  return std::isfinite(eps) ? eps : 0;
}

// An orthonormal basis of the span of `p` (modified Gram-Schmidt over the
// points in order, a residual below 1e-9 of the longest point dropped).
std::vector<Point> span_basis(const std::vector<Point>& p) {
  double longest = 0;
  for (const Point& q : p)
    longest = std::max(longest, std::sqrt(std::inner_product(q.begin(), q.end(), q.begin(), 0.0)));
  std::vector<Point> basis;
  for (const Point& q : p) {
    Point r = q;
    for (const Point& b : basis) {
      const double k = std::inner_product(r.begin(), r.end(), b.begin(), 0.0);
      for (int d = 0; d < kDim; ++d) r[size_t(d)] -= k * b[size_t(d)];
    }
    const double len = std::sqrt(std::inner_product(r.begin(), r.end(), r.begin(), 0.0));
    if (!(len > 1e-9 * longest)) continue;
    for (double& v : r) v /= len;
    basis.push_back(r);
    if (basis.size() == size_t(kDim)) break;
  }
  return basis;
}

// Drops the points of `p` (sorted, distinct, their hull holding the origin)
// that are no vertex of their hull. The hull is taken in the points' own span
// (their coordinates on span_basis when they span fewer than 6 dimensions);
// with a span below 2 dimensions, or when Qhull fails, every point is kept.
void keep_hull_vertices(std::vector<Point>& p) {
  const std::vector<Point> basis = span_basis(p);
  const int dim = int(basis.size());
  if (dim < 2 || p.size() <= size_t(dim + 1)) return;
  std::vector<double> coords;
  coords.reserve(p.size() * size_t(dim));
  for (const Point& q : p) {
    if (dim == kDim)
      coords.insert(coords.end(), q.begin(), q.end());
    else
      for (const Point& b : basis) coords.push_back(std::inner_product(q.begin(), q.end(), b.begin(), 0.0));
  }
  std::vector<char> vertex(p.size(), 0);
  const bool built = with_hull(dim, int(p.size()), coords.data(), [&](qhT* qh) {
    vertexT* vertex_it;
    for (vertex_it = qh->vertex_list; vertex_it && vertex_it->next; vertex_it = vertex_it->next) {
      const int id = qh_pointid(qh, vertex_it->point);
      if (id >= 0 && size_t(id) < p.size()) vertex[size_t(id)] = 1;
    }
  });
  if (!built) return;
  size_t kept = 0;
  for (size_t i = 0; i < p.size(); ++i)
    if (vertex[i]) p[kept++] = p[i];
  p.resize(kept);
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
  Point* first = reinterpret_cast<Point*>(w.data());
  const size_t n = size_t(sort_unique(first, first + w.size() / kDim) - first);
  double eps = 0;
  if (n <= kDim) return 0;  // fewer than 7 points span less than 6 dimensions
  with_hull(kDim, int(n), w.data(), [&](qhT* qh) { eps = epsilon_of(qh); });
  return eps;
}

double linf_epsilon(const std::vector<double>& w, uint32_t edges) {
  using namespace wrench_space_internal;
  std::vector<double> l1 = w;
  if (!(ferrari_canny_epsilon(l1) > 0) || edges == 0) return 0;
  // Each contact's points sorted, then the contacts in the order of those
  // lists: the sum's rounding depends on the set of contacts alone.
  const Point* all = reinterpret_cast<const Point*>(w.data());
  std::vector<std::vector<Point>> cones;
  for (size_t c = 0; c < w.size() / kDim / edges; ++c) {
    cones.emplace_back(all + c * edges, all + (c + 1) * edges);
    std::sort(cones.back().begin(), cones.back().end());
  }
  std::sort(cones.begin(), cones.end());
  std::vector<Point> sum = {Point{}}, next;
  for (size_t c = 0; c < cones.size(); ++c) {
    next = sum;  // the contact pushing with no force: {0} of its set
    for (const Point& s : sum)
      for (const Point& e : cones[c]) {
        Point p;
        for (int d = 0; d < kDim; ++d) p[size_t(d)] = s[size_t(d)] + e[size_t(d)];
        next.push_back(p);
      }
    next.resize(size_t(sort_unique(next.data(), next.data() + next.size()) - next.data()));
    if (c + 1 == cones.size()) break;
    keep_hull_vertices(next);
    sum.swap(next);
  }
  if (next.size() <= size_t(kDim)) return 0;
  double eps = 0;
  with_hull(kDim, int(next.size()), next.data()->data(), [&](qhT* qh) { eps = epsilon_of(qh); });
  return eps;
}

}  // namespace wrench
