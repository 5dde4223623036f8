// CPU against a real GPU (--backend cuda, no emulation), per spec section 7:
// identical surface, normals and integer terms, every score within 1e-12,
// the same best grasps except between scores that close. Skipped where no
// CUDA device is usable (CI); tests/gpu/run.sh runs and counts them on a GPU
// machine, on the built-in satellite (both layouts) and on a large box.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cmath>
#include <ostream>
#include <string>

#include "backend_compare.hpp"
#include "graspmap/metric_set.hpp"
#include "graspmap/sweep.hpp"
#include "backends/cuda/sweep_device.hpp"
#include "graspmap/target.hpp"
#include "plugin_test_util.hpp"

using namespace graspmap;

namespace {

struct Case {
  const char* name;
  const char* source;
  double leaf;
  GridLayout layout;
};

void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

class GpuDevice : public ::testing::TestWithParam<Case> {
 protected:
  void SetUp() override {
    unsetenv("GRASPMAP_CUDA_EMULATE");
    try {
      device_ = open_cuda_device()->describe();
    } catch (const std::exception& e) {
      GTEST_SKIP() << e.what();
    }
  }
  std::string device_;
};

PluginRegistry& registry() { return test::builtin_registry(); }

PreparedTarget prepare(const Case& c, bool on_device) {
  TargetRequest req;
  req.source = c.source;
  req.options = {{"leaf", std::to_string(c.leaf)}};
  VoxelSet set = read_target(registry(), req, nullptr);
  Gripper g = gripper_preset("robotiq-2f85", set.leaf);
  LayoutPlan plan = plan_layout(set, grid_margin(g, set.leaf, 0), c.layout, 0);
  return prepare_target(std::move(set), std::move(plan), NormalParams{}, 0, on_device);
}

TEST_P(GpuDevice, SameSurfaceNormalsTermsScoresAndGrasps) {
  const Case& c = GetParam();
  std::printf("device: %s\n", device_.c_str());
  PreparedTarget cpu = prepare(c, false), gpu = prepare(c, true);
  test::expect_same_surface(cpu.surface, gpu.surface);
  std::vector<SelectedMetric> metrics = select_metrics(registry(), "1,2,3,4,5,6,7", {});
  Gripper g = gripper_preset("robotiq-2f85", cpu.leaf);
  ProbeSetup st = make_probe_setup(g, cpu.leaf, metric_needs(metrics));
  std::vector<uint32_t> voxels(cpu.surface.voxels.size());
  for (uint32_t i = 0; i < voxels.size(); ++i) voxels[i] = i;
  SweepOptions o;
  o.exact_terms = true;  // the device counts every term
  const SweepResult a = run_sweep(cpu.grid, cpu.surface, st, metrics, voxels, o);
  o.backend = Backend::Cuda;
  const SweepResult b = run_sweep(cpu.grid, cpu.surface, st, metrics, voxels, o);
  test::expect_same_sweep(a, b, metrics, 1e-12);
  for (size_t m = 0; m < metrics.size(); ++m) {
    auto ga = best_grasps(a, a.scores[m], cpu.surface, cpu.leaf, 0, 10, g.width / 2);
    auto gb = best_grasps(b, b.scores[m], cpu.surface, cpu.leaf, 0, 10, g.width / 2);
    ASSERT_EQ(ga.size(), gb.size()) << metrics[m].name;
    for (size_t i = 0; i < ga.size(); ++i) {
      EXPECT_LE(std::fabs(ga[i].score - gb[i].score), 1e-12) << metrics[m].name << " grasp " << i;
      bool near_tie = false;  // spec 7: lists may differ only between scores within 1e-12
      for (size_t c2 = 0; c2 < a.scores[m].size(); ++c2)
        near_tie = near_tie || (c2 != ga[i].candidate && std::fabs(a.scores[m][c2] - ga[i].score) <= 1e-12);
      if (!near_tie) {
        EXPECT_EQ(ga[i].candidate, gb[i].candidate) << metrics[m].name << " grasp " << i;
      }
    }
  }
  std::printf("%s: %llu candidates, cpu %.3f s (%d threads), gpu %.3f s: %.1fx\n", c.name,
              (unsigned long long)a.candidates(), a.seconds, a.threads, b.seconds,
              b.seconds > 0 ? a.seconds / b.seconds : 0.0);
}

INSTANTIATE_TEST_SUITE_P(Targets, GpuDevice,
                         ::testing::Values(Case{"satellite_dense", "builtin:satellite", 0.01, GridLayout::Dense},
                                           Case{"satellite_sparse", "builtin:satellite", 0.01, GridLayout::Sparse},
                                           Case{"large_box", "builtin:box:0.8x0.6x0.4", 0.004, GridLayout::Dense}),
                         [](const auto& i) { return std::string(i.param.name); });

}  // namespace
