// The generalised winding number of a triangle soup (Jacobson, Kavan and
// Sorkine-Hornung 2013): w(q) = sum over triangles of their signed solid angle
// seen from q, over 4 pi. For a closed, outward-oriented surface it is 1 inside
// and 0 outside; a hole or a crack lowers it only near the hole, by the solid
// angle the hole subtends; an open sheet gives a smooth field that jumps by 1
// across the sheet.
//
// Evaluated hierarchically (Barill, Dickson, Schmidt, Levin and Jacobson 2018):
// a bounding-volume hierarchy of triangles, each node with its area-weighted
// centre p, its radius r (the farthest corner from p) and its vector area
// N = sum of n_t a_t; a node whose centre is farther than beta r from q
// contributes its far-field term, the solid angle's Taylor expansion about p
// to second order (r = p - q, M = sum of a_t n_t (c_t - p)^T over its
// triangles of centroid c_t): r . N / |r|^3 + tr(M) / |r|^3 - 3 r^T M r / |r|^5;
// the others are opened, down to leaves summed exactly (van Oosterom and
// Strackee 1983).
// A query walks the tree in a fixed order on one thread, so its bits do not
// depend on the thread count, nor on what other queries run beside it.
#pragma once

#include <cstdint>
#include <vector>

#include "graspmap/core/geometry.hpp"

namespace graspmap::io {

// Signed solid angle of triangle (a, b, c) seen from the origin, in
// steradians: positive when the origin is on the side its normal
// (b - a) x (c - a) points away from.
double triangle_solid_angle(const Vec3& a, const Vec3& b, const Vec3& c);

class WindingNumber {
 public:
  static constexpr double kDefaultBeta = 2.0;
  // `corners` holds three corners per triangle (a, b, c, a, b, c, ...).
  explicit WindingNumber(std::vector<Vec3> corners, double beta = kDefaultBeta);
  // The hierarchical evaluation.
  double operator()(const Vec3& q) const;
  // The direct O(n) sum over every triangle (for tests and checks).
  double exact(const Vec3& q) const;
  size_t triangles() const { return tri_.size() / 3; }
  size_t nodes() const { return nodes_.size(); }
  uint64_t bytes() const { return tri_.size() * sizeof(Vec3) + nodes_.size() * sizeof(Node); }
  // Bytes of the tree of n triangles, before it is built: at most 8 n + 2^16
  // triangles once the long ones are cut.
  static uint64_t bytes_for(uint64_t n) {
    return (8 * n + 65536) * (3 * sizeof(Vec3) + 2 * sizeof(Node) / kLeafSize + 8);
  }

 private:
  static constexpr uint32_t kLeafSize = 4;
  struct Node {
    Vec3 centre, area;   // area-weighted centre; vector area (sum of n_t a_t)
    double m[9] = {0, 0, 0, 0, 0, 0, 0, 0, 0};  // second moment: sum of a_t n_t (c_t - centre)^T, row-major
    double far2 = 0;     // (beta r)^2: beyond it the dipole term stands for the node
    uint32_t first = 0, count = 0;  // triangles [first, first + count) of a leaf
    uint32_t right = 0;  // the second child (the first is the next node); 0 for a leaf
  };
  uint32_t build(std::vector<uint32_t>& order, uint32_t lo, uint32_t hi, const std::vector<Vec3>& centroid,
                 const std::vector<Vec3>& corners);
  std::vector<Vec3> tri_;  // corners in the tree's triangle order
  std::vector<Node> nodes_;
  double beta2_;
};

}  // namespace graspmap::io
