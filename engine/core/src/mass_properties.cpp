#include "graspmap/core/mass_properties.hpp"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

namespace graspmap {

namespace mass_properties_internal {

using Wide = __int128;

// Moments of unit-density voxels in voxel units, relative to a reference
// corner, each scaled by an integer so that every sum is an exact integer
// (any order of summation gives the same bits).
struct ExactMoments {
  Wide volume = 0;          // V
  Wide first2[3] = {};      // 2 S_a
  Wide square3[3] = {};     // 3 S_aa
  Wide product4[3] = {};    // 4 S_xy, 4 S_xz, 4 S_yz
};

void add_run(ExactMoments& m, int64_t a, int64_t b, int64_t j, int64_t k) {
  const Wide n = b - a, x2 = Wide(b) * b - Wide(a) * a, x3 = Wide(b) * b * b - Wide(a) * a * a;
  const Wide y2 = 2 * j + 1, z2 = 2 * k + 1;
  m.volume += n;
  m.first2[0] += x2;
  m.first2[1] += n * y2;
  m.first2[2] += n * z2;
  m.square3[0] += x3;
  m.square3[1] += n * (3 * Wide(j) * j + 3 * j + 1);
  m.square3[2] += n * (3 * Wide(k) * k + 3 * k + 1);
  m.product4[0] += x2 * y2;
  m.product4[1] += x2 * z2;
  m.product4[2] += n * y2 * z2;
}

ExactMoments exact_moments(const VoxelRuns& voxels, Index3 ref) {
  ExactMoments m;
  for (const VoxelRun& r : voxels.runs())
    add_run(m, int64_t(r.i0) - ref.i, int64_t(r.i1) - ref.i, int64_t(r.j) - ref.j, int64_t(r.k) - ref.k);
  return m;
}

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

MassProperties mass_properties(const VoxelRuns& voxels, double leaf, std::optional<double> mass,
                               double density) {
  using namespace mass_properties_internal;
  if (voxels.empty()) throw std::runtime_error("the target has no occupied voxel: it has no mass");
  require_positive("the leaf size", leaf, "m");
  if (mass) require_positive("the target's mass", *mass, "kg");
  else require_positive("the target's density", density, "kg/m^3");

  const Index3 ref = reference_corner(voxels);
  const ExactMoments m = exact_moments(voxels, ref);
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
