// Jaw contacts on surface voxels along x, as the wrench metric's maths
// (plugins/metrics/wrench/wrench_space.hpp) reads them: for the tests of that
// maths and its cost benchmark.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "wrench/wrench_space.hpp"

namespace test {

// Contacts with inward normals along x, and the frame whose binormal z gives
// t1 = z for them (docs/metrics.md 3); voxels of a 1 cm leaf.
struct WrenchContacts {
  static constexpr double kLeaf = 0.01;
  std::vector<int32_t> voxels;
  std::vector<double> normals;
  std::vector<wrench::Contact> list;
  gm_frame frame{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::array<double, 3> com{0, 0, 0};

  void add(uint32_t side, int32_t i, int32_t j, int32_t k, double nx) {
    list.push_back({side, uint32_t(voxels.size() / 3)});
    voxels.insert(voxels.end(), {i, j, k});
    normals.insert(normals.end(), {nx, 0, 0});
  }

  // cone_wrenches of every contact: 6 numbers per edge.
  std::vector<double> wrenches(double mu, uint32_t edges, double torque_scale) const {
    gm_contact_geometry g{};
    g.struct_size = sizeof g;
    g.frames = &frame;
    g.surface_voxels = voxels.data();
    g.surface_normals = normals.data();
    g.surface_count = voxels.size() / 3;
    std::copy(com.begin(), com.end(), g.centre_of_mass);
    wrench::ConeSettings cone;
    cone.mu = mu;
    cone.edges = edges;
    cone.torque_scale = torque_scale;
    std::vector<double> w;
    wrench::cone_wrenches(list, g, frame, kLeaf, cone, w);
    return w;
  }
};

}  // namespace test
