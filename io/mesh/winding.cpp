// Hierarchical generalised winding number (see graspmap/io/winding.hpp).
#include "graspmap/io/winding.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace graspmap::io {

namespace {
constexpr double kFourPi = 12.566370614359172953850573533118;

double longest2(const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e0 = b - a, e1 = c - b, e2 = a - c;
  return std::max(dot(e0, e0), std::max(dot(e1, e1), dot(e2, e2)));
}

// A triangle much longer than the others (a boom's sliver, a panel of two
// triangles) makes every node above it large, so that no query can take those
// nodes' far-field term and most of the tree is opened. Such triangles are
// cut at the midpoint of their longest edge until no edge exceeds twice the
// median longest edge (the solid angles of the parts add up to the
// triangle's); at most 8 times the triangles plus 2^16, the limit doubling
// until that holds.
std::vector<Vec3> split_long_triangles(std::vector<Vec3> in) {
  const size_t n = in.size() / 3;
  std::vector<double> len(n);
  for (size_t t = 0; t < n; ++t) len[t] = longest2(in[3 * t], in[3 * t + 1], in[3 * t + 2]);
  std::nth_element(len.begin(), len.begin() + long(n / 2), len.end());
  double lim2 = 4.0 * len[n / 2];
  if (!(lim2 > 0)) return in;
  const size_t cap = 8 * n + 65536;
  // Each retry raises the limit by a growing factor (4, 16, 256, ...), so a
  // mesh whose longest edge is astronomically longer than its median (a
  // hostile file) needs a handful of passes, not hundreds.
  double grow = 4.0;
  for (;;) {
    std::vector<Vec3> out;
    out.reserve(in.size());
    std::vector<std::array<Vec3, 3>> stack;
    bool over = false;
    for (size_t t = 0; t < n && !over; ++t) {
      stack.push_back({in[3 * t], in[3 * t + 1], in[3 * t + 2]});
      // The cap is checked per piece, not per input triangle: one triangle
      // far longer than the median would otherwise split without bound.
      while (!stack.empty() && !over) {
        const std::array<Vec3, 3> tr = stack.back();
        stack.pop_back();
        const Vec3 e[3] = {tr[1] - tr[0], tr[2] - tr[1], tr[0] - tr[2]};
        int k = 0;
        for (int i = 1; i < 3; ++i)
          if (dot(e[i], e[i]) > dot(e[k], e[k])) k = i;
        // Edge k runs from corner k to corner k+1; the opposite corner is k+2.
        const Vec3 a = tr[size_t(k)], b = tr[size_t((k + 1) % 3)], c = tr[size_t((k + 2) % 3)];
        const Vec3 m = 0.5 * (a + b);
        // An edge a few ulps long (a limit below the coordinates' precision)
        // cannot be halved: its midpoint rounds to an end. Keep it as it is.
        const bool unsplittable = (m.x == a.x && m.y == a.y && m.z == a.z) || (m.x == b.x && m.y == b.y && m.z == b.z);
        if (dot(e[k], e[k]) <= lim2 || unsplittable) {
          out.insert(out.end(), tr.begin(), tr.end());
          over = out.size() / 3 > cap;
          continue;
        }
        stack.push_back({m, b, c});
        stack.push_back({a, m, c});
      }
    }
    if (!over) return out;
    lim2 *= grow;
    grow = std::min(grow * grow, 1e300);
  }
}

}  // namespace

double triangle_solid_angle(const Vec3& a, const Vec3& b, const Vec3& c) {
  const double la = norm(a), lb = norm(b), lc = norm(c);
  const double det = dot(a, cross(b, c));
  const double den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
  return 2.0 * std::atan2(det, den);
}

WindingNumber::WindingNumber(std::vector<Vec3> corners, double beta) : beta2_(beta * beta) {
  if (corners.size() % 3 != 0) throw std::invalid_argument("WindingNumber: corners must come in threes");
  if (corners.empty()) throw std::invalid_argument("WindingNumber: no triangles");
  corners = split_long_triangles(std::move(corners));
  const size_t n = corners.size() / 3;
  if (n >= (size_t(1) << 31)) throw std::invalid_argument("WindingNumber: too many triangles");
  std::vector<Vec3> centroid(n);
  for (size_t t = 0; t < n; ++t)
    centroid[t] = (1.0 / 3.0) * (corners[3 * t] + corners[3 * t + 1] + corners[3 * t + 2]);
  std::vector<uint32_t> order(n);
  for (size_t t = 0; t < n; ++t) order[t] = uint32_t(t);
  nodes_.reserve(2 * (n / kLeafSize + 1));
  build(order, 0, uint32_t(n), centroid, corners);
  tri_.resize(corners.size());
  for (size_t t = 0; t < n; ++t)
    for (int v = 0; v < 3; ++v) tri_[3 * t + size_t(v)] = corners[3 * size_t(order[t]) + size_t(v)];
}

uint32_t WindingNumber::build(std::vector<uint32_t>& order, uint32_t lo, uint32_t hi,
                              const std::vector<Vec3>& centroid, const std::vector<Vec3>& corners) {
  const uint32_t id = uint32_t(nodes_.size());
  nodes_.emplace_back();
  // Moments of the node: vector area and area-weighted centre.
  Vec3 area, wc;
  double atot = 0;
  double lo3[3] = {INFINITY, INFINITY, INFINITY}, hi3[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (uint32_t s = lo; s < hi; ++s) {
    const uint32_t t = order[s];
    const Vec3 &a = corners[3 * size_t(t)], &b = corners[3 * size_t(t) + 1], &c = corners[3 * size_t(t) + 2];
    const Vec3 nt = 0.5 * cross(b - a, c - a);
    const double at = norm(nt);
    area = area + nt;
    wc = wc + at * centroid[t];
    atot += at;
    for (int ax = 0; ax < 3; ++ax)
      lo3[ax] = std::min(lo3[ax], centroid[t][ax]), hi3[ax] = std::max(hi3[ax], centroid[t][ax]);
  }
  Vec3 centre = atot > 0 ? (1.0 / atot) * wc : centroid[order[lo]];
  double r2 = 0;
  for (uint32_t s = lo; s < hi; ++s)
    for (int v = 0; v < 3; ++v) {
      const Vec3 d = corners[3 * size_t(order[s]) + size_t(v)] - centre;
      r2 = std::max(r2, dot(d, d));
    }
  {
    Node& nd = nodes_[id];
    nd.centre = centre, nd.area = area, nd.far2 = beta2_ * r2;
    for (uint32_t s = lo; s < hi; ++s) {
      const uint32_t t = order[s];
      const Vec3 &a = corners[3 * size_t(t)], &b = corners[3 * size_t(t) + 1], &c = corners[3 * size_t(t) + 2];
      const Vec3 nt = 0.5 * cross(b - a, c - a), d = centroid[t] - centre;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) nd.m[3 * i + j] += nt[i] * d[j];
    }
  }
  if (hi - lo <= kLeafSize) {
    nodes_[id].first = lo, nodes_[id].count = hi - lo;
    return id;
  }
  // Median split along the widest extent of the centroids; ties broken by
  // index, so the tree is a function of the triangles alone.
  int ax = 0;
  for (int a = 1; a < 3; ++a)
    if (hi3[a] - lo3[a] > hi3[ax] - lo3[ax]) ax = a;
  const uint32_t mid = lo + (hi - lo) / 2;
  std::nth_element(order.begin() + lo, order.begin() + mid, order.begin() + hi, [&](uint32_t x, uint32_t y) {
    const double cx = centroid[x][ax], cy = centroid[y][ax];
    return cx != cy ? cx < cy : x < y;
  });
  build(order, lo, mid, centroid, corners);
  const uint32_t right = build(order, mid, hi, centroid, corners);
  nodes_[id].right = right;
  return id;
}

double WindingNumber::operator()(const Vec3& q) const {
  uint32_t stack[128];
  int sp = 0;
  stack[sp++] = 0;
  double sum = 0;
  while (sp > 0) {
    const Node& nd = nodes_[stack[--sp]];
    const Vec3 d = nd.centre - q;
    const double d2 = dot(d, d);
    if (d2 > nd.far2) {
      const double inv3 = 1.0 / (d2 * std::sqrt(d2));
      const double* M = nd.m;
      const double rMr = d.x * (M[0] * d.x + M[1] * d.y + M[2] * d.z) + d.y * (M[3] * d.x + M[4] * d.y + M[5] * d.z) +
                         d.z * (M[6] * d.x + M[7] * d.y + M[8] * d.z);
      sum += (dot(d, nd.area) + M[0] + M[4] + M[8] - 3.0 * rMr / d2) * inv3;
      continue;
    }
    if (nd.right == 0) {
      for (uint32_t t = nd.first; t < nd.first + nd.count; ++t)
        sum += triangle_solid_angle(tri_[3 * size_t(t)] - q, tri_[3 * size_t(t) + 1] - q, tri_[3 * size_t(t) + 2] - q);
      continue;
    }
    // Right child pushed first: the left one is walked first (a fixed order).
    stack[sp++] = nd.right;
    stack[sp++] = uint32_t(&nd - nodes_.data()) + 1;
    if (sp > 126) throw std::logic_error("WindingNumber: tree deeper than its walk stack");
  }
  return sum / kFourPi;
}

double WindingNumber::exact(const Vec3& q) const {
  double sum = 0;
  for (size_t t = 0; t < tri_.size() / 3; ++t) sum += triangle_solid_angle(tri_[3 * t] - q, tri_[3 * t + 1] - q, tri_[3 * t + 2] - q);
  return sum / kFourPi;
}

}  // namespace graspmap::io
