#include "graspmap/core/mass_properties.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace graspmap {

namespace mass_properties_internal {

Index3 reference_corner(const VoxelRuns& voxels) {
  Index3 ref = {voxels.runs().front().i0, voxels.runs().front().j, voxels.runs().front().k};
  for (const VoxelRun& r : voxels.runs()) {
    ref.i = std::min(ref.i, r.i0);
    ref.j = std::min(ref.j, r.j);
  }
  return ref;
}

void require_positive(const char* what, double v, const char* unit) {
  if (std::isfinite(v) && v > 0) return;
  std::ostringstream s;
  s.precision(17);
  s << what << " must be finite and > 0 " << unit << " (got " << v << ")";
  throw std::runtime_error(s.str());
}

}  // namespace mass_properties_internal

// sum of x over a <= x < b, and of x^2: P(b) - P(a) with P(n) = n (n - 1) / 2
// and Q(n) = (n - 1) n (2n - 1) / 6 (P(n + 1) - P(n) = n, Q(n + 1) - Q(n) = n^2,
// both integers for every integer n).
void VoxelMoments::add_run(int64_t a, int64_t b, int64_t j, int64_t k) {
  auto p = [](Wide n) { return n * (n - 1) / 2; };
  auto q = [](Wide n) { return (n - 1) * n * (2 * n - 1) / 6; };
  add_row(b - a, p(b) - p(a), q(b) - q(a), j, k);
}

// The unit cubes [x, x + 1): sum (2x + 1) = 2 sx + n and
// sum (3x^2 + 3x + 1) = 3 sxx + 3 sx + n, the integers add_run's closed forms give.
void VoxelMoments::add_row(int64_t n, Wide sx, Wide sxx, int64_t j, int64_t k) {
  const Wide x2 = 2 * sx + n, x3 = 3 * sxx + 3 * sx + n;
  const Wide y2 = 2 * j + 1, z2 = 2 * k + 1;
  volume += n;
  first2[0] += x2;
  first2[1] += n * y2;
  first2[2] += n * z2;
  square3[0] += x3;
  square3[1] += n * (3 * Wide(j) * j + 3 * j + 1);
  square3[2] += n * (3 * Wide(k) * k + 3 * k + 1);
  product4[0] += x2 * y2;
  product4[1] += x2 * z2;
  product4[2] += n * y2 * z2;
}

VoxelMoments& VoxelMoments::operator+=(const VoxelMoments& o) {
  volume += o.volume;
  for (int a = 0; a < 3; ++a) {
    first2[a] += o.first2[a];
    square3[a] += o.square3[a];
    product4[a] += o.product4[a];
  }
  return *this;
}

VoxelMoments voxel_moments(const VoxelRuns& voxels, Index3 ref) {
  VoxelMoments m;
  for (const VoxelRun& r : voxels.runs())
    m.add_run(int64_t(r.i0) - ref.i, int64_t(r.i1) - ref.i, int64_t(r.j) - ref.j, int64_t(r.k) - ref.k);
  return m;
}

MassProperties mass_properties(const VoxelRuns& voxels, double leaf, std::optional<double> mass,
                               double density) {
  if (voxels.empty()) throw std::runtime_error("the target has no occupied voxel: it has no mass");
  const Index3 ref = mass_properties_internal::reference_corner(voxels);
  return mass_properties(voxel_moments(voxels, ref), ref, leaf, mass, density);
}

MassProperties mass_properties(const VoxelMoments& m, Index3 ref, double leaf, std::optional<double> mass,
                               double density) {
  using namespace mass_properties_internal;
  if (m.volume == 0) throw std::runtime_error("the target has no occupied voxel: it has no mass");
  require_positive("the leaf size", leaf, "m");
  if (mass) require_positive("the target's mass", *mass, "kg");
  else require_positive("the target's density", density, "kg/m^3");

  using Real = long double;
  const Real v = Real(m.volume);
  Real mean[3], central[3][3];
  for (int a = 0; a < 3; ++a) mean[a] = Real(m.first2[a]) / 2 / v;
  for (int a = 0; a < 3; ++a) central[a][a] = Real(m.square3[a]) / 3 - v * mean[a] * mean[a];
  const int pair[3][2] = {{0, 1}, {0, 2}, {1, 2}};
  for (int p = 0; p < 3; ++p) {
    const int a = pair[p][0], b = pair[p][1];
    central[a][b] = central[b][a] = Real(m.product4[p]) / 4 - v * mean[a] * mean[b];
  }

  MassProperties out;
  const double h3 = leaf * leaf * leaf;
  out.volume = double(v) * h3;
  out.mass = mass ? *mass : density * out.volume;
  const double ref_index[3] = {double(ref.i), double(ref.j), double(ref.k)};
  double com[3];
  for (int a = 0; a < 3; ++a) com[a] = double((Real(ref_index[a]) + mean[a]) * Real(leaf));
  out.centre_of_mass = {com[0], com[1], com[2]};
  // Per unit voxel volume: (mass / V) x h^2 turns voxel-unit moments into kg m^2.
  const Real scale = Real(out.mass) / v * Real(leaf) * Real(leaf);
  const Real trace = central[0][0] + central[1][1] + central[2][2];
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      out.inertia[a][b] = double(scale * (a == b ? trace - central[a][a] : -central[a][b]));
  return out;
}

}  // namespace graspmap
