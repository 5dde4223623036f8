// Comparisons of the cuda backend (emulated or on a GPU) against the CPU
// path: spec section 7's cross-backend rule.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "graspmap/surface.hpp"
#include "graspmap/sweep.hpp"

namespace graspmap::test {

// The same voxels, keys and normals (bit for bit: the frames depend on them).
inline void expect_same_surface(const Surface& a, const Surface& b) {
  ASSERT_EQ(a.keys, b.keys);
  ASSERT_EQ(a.voxels.size(), b.voxels.size());
  ASSERT_EQ(a.normals.size(), b.normals.size());
  for (size_t v = 0; v < a.normals.size(); ++v) {
    ASSERT_EQ(a.voxels[v], b.voxels[v]) << v;
    ASSERT_EQ(std::memcmp(&a.normals[v], &b.normals[v], sizeof(Vec3)), 0)
        << "normal of surface voxel " << v << ": (" << a.normals[v].x << ", " << a.normals[v].y << ", "
        << a.normals[v].z << ") against (" << b.normals[v].x << ", " << b.normals[v].y << ", " << b.normals[v].z
        << ")";
  }
}

// Identical integer terms; every score within `tol` (0: identical).
inline void expect_same_sweep(const SweepResult& cpu, const SweepResult& dev,
                              const std::vector<SelectedMetric>& metrics, double tol) {
  ASSERT_EQ(dev.terms.size(), cpu.terms.size());
  for (size_t c = 0; c < cpu.terms.size(); ++c) ASSERT_TRUE(dev.terms[c] == cpu.terms[c]) << "terms of candidate " << c;
  ASSERT_EQ(dev.scores.size(), cpu.scores.size());
  for (size_t m = 0; m < metrics.size(); ++m)
    for (size_t c = 0; c < cpu.terms.size(); ++c) {
      if (tol == 0)
        ASSERT_EQ(dev.scores[m][c], cpu.scores[m][c]) << metrics[m].name << " candidate " << c;
      else
        ASSERT_LE(std::fabs(dev.scores[m][c] - cpu.scores[m][c]), tol) << metrics[m].name << " candidate " << c;
    }
}

}  // namespace graspmap::test
