#include "graspmap/plan/mass_summary.hpp"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace graspmap {

PrincipalInertia principal_inertia(const MassProperties& m) {
  Eigen::Matrix3d t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t(r, c) = m.inertia[r][c];
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(t);
  PrincipalInertia p;
  for (int a = 0; a < 3; ++a) {
    p.moments[size_t(a)] = es.eigenvalues()(a);
    Eigen::Vector3d v = es.eigenvectors().col(a);
    int largest = 0;
    for (int i = 1; i < 3; ++i)
      if (std::abs(v(i)) > std::abs(v(largest))) largest = i;
    if (v(largest) < 0) v = -v;
    p.axes[size_t(a)] = {v(0), v(1), v(2)};
  }
  return p;
}

double closing_line_distance(const Vec3& point, const Frame& grasp, const Gripper& gripper) {
  const Vec3 centre = grasp.o + (gripper.depth / 2) * grasp.y;
  const Vec3 d = point - centre;
  const double along = dot(d, grasp.x);
  return norm(d - along * grasp.x);
}

double radius_of_gyration(const MassProperties& m) {
  if (!(m.mass > 0)) return 0;
  return std::sqrt((m.inertia[0][0] + m.inertia[1][1] + m.inertia[2][2]) / (2 * m.mass));
}

}  // namespace graspmap
