// The cuda backend (sweep_device.hpp) without a GPU: the emulated device
// runs the kernel bodies of sweep_kernels.hpp on the host, so every line the
// GPU executes, the batching, the upload layout, the surface mask, the
// normals and the CPU fallback for metrics without a device formula are
// checked here against the CPU path; tests/gpu/run.sh repeats the comparison
// on a real GPU. Also: the plugins' GPU declaration (gpu_formula) and the
// one-line refusal of --backend cuda where no device is usable.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <cstring>
#include <fstream>
#include <string>
#include <type_traits>

#include "graspmap/metric_set.hpp"
#include "graspmap/plugin_host.hpp"
#include "graspmap/sweep.hpp"
#include "backends/cuda/sweep_device.hpp"
#include "graspmap/target.hpp"
#include "backend_compare.hpp"
#include "plugin_test_util.hpp"
#include "run_cli.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

const std::string kGpuDir = GRASPMAP_TEST_GPU_PLUGIN_DIR;

// GRASPMAP_CUDA_EMULATE=1 for one test.
struct Emulate {
  Emulate() { setenv("GRASPMAP_CUDA_EMULATE", "1", 1); }
  ~Emulate() { unsetenv("GRASPMAP_CUDA_EMULATE"); }
};

PluginRegistry& registry() {
  static PluginRegistry reg = [] {
    PluginRegistry r;
    r.discover({kGpuDir});
    return r;
  }();
  return reg;
}

// A plate with a rod and a ring: flat faces, curved ones, thin parts.
VoxelSet shapes(double h) {
  return test::voxels_where(h, {-30, -24, -6}, {30, 24, 26}, [](const Vec3& c) {
    const bool plate = c.z < 0 && std::abs(c.x) < 0.12 && std::abs(c.y) < 0.09;
    const bool rod = c.z >= 0 && c.z < 0.2 && c.x * c.x + c.y * c.y < 0.0004;
    const double r = std::sqrt((c.x - 0.06) * (c.x - 0.06) + c.y * c.y);
    const bool ring = c.z > 0.05 && c.z < 0.08 && r > 0.03 && r < 0.04;
    return plate || rod || ring;
  });
}

PreparedTarget target(GridLayout layout, bool device_surface, double h = 0.005) {
  VoxelSet set = shapes(h);
  Gripper g = gripper_preset("robotiq-2f85", h);
  LayoutPlan plan = plan_layout(set, grid_margin(g, h, 0), layout, 0);
  return prepare_target(std::move(set), std::move(plan), NormalParams{}, 2, device_surface);
}

class CudaEmulated : public ::testing::TestWithParam<GridLayout> {};

TEST_P(CudaEmulated, SurfaceAndNormalsMatchTheCpu) {
  Emulate e;
  PreparedTarget cpu = target(GetParam(), false), dev = target(GetParam(), true);
  ASSERT_EQ(cpu.grid.layout(), GetParam());
  ASSERT_GT(cpu.surface.voxels.size(), 1000u);
  test::expect_same_surface(cpu.surface, dev.surface);
}

TEST_P(CudaEmulated, SweepMatchesTheCpuForEveryMetricAndBatchSize) {
  Emulate e;
  PreparedTarget t = target(GetParam(), false);
  // The seven built-ins (device formulas), a user metric declaring M1 on the
  // GPU, and one without a device formula (scored on the host).
  std::vector<SelectedMetric> metrics =
      select_metrics(registry(), "1,2,3,4,5,6,7,test-gpu-m1,test-gpu-old-table", {"penalty=3"});
  Gripper g = gripper_preset("robotiq-2f85", t.leaf);
  ProbeSetup st = make_probe_setup(g, t.leaf, metric_needs(metrics));
  std::vector<uint32_t> voxels;
  for (uint32_t i = 0; i < t.surface.voxels.size(); i += 3) voxels.push_back(i);
  SweepOptions o;
  o.rolls = 3;
  o.standoff = 0.002;
  o.threads = 2;
  o.exact_terms = true;  // the device counts every term
  const SweepResult cpu = run_sweep(t.grid, t.surface, st, metrics, voxels, o);
  o.backend = Backend::Cuda;
  for (uint64_t batch : {uint64_t(0), uint64_t(1), uint64_t(37)}) {
    o.device_batch_voxels = batch;
    const SweepResult dev = run_sweep(t.grid, t.surface, st, metrics, voxels, o);
    EXPECT_EQ(dev.device, "emulated on the host (GRASPMAP_CUDA_EMULATE=1)");
    SCOPED_TRACE("batch " + std::to_string(batch));
    test::expect_same_sweep(cpu, dev, metrics, 0.0);  // the host's own arithmetic: identical
    // The host-scored metric is named, and only it.
    ASSERT_EQ(dev.notes.size(), 1u);
    EXPECT_NE(dev.notes[0].find("'test-gpu-old-table' has no GPU implementation"), std::string::npos) << dev.notes[0];
  }
  // The terms are not trivial: collisions, hits and normals occur.
  uint64_t coll = 0, hits = 0, normals = 0;
  for (const ProbeTerms& p : cpu.terms) {
    coll += p.collisions;
    hits += p.hits;
    normals += p.hits_with_normal;
  }
  EXPECT_GT(coll, 0u);
  EXPECT_GT(hits, 0u);
  EXPECT_GT(normals, 0u);
}

INSTANTIATE_TEST_SUITE_P(Layouts, CudaEmulated, ::testing::Values(GridLayout::Dense, GridLayout::Sparse),
                         [](const auto& i) { return std::string(layout_name(i.param)); });

// ---- the plugins' GPU declaration ------------------------------------------

TEST(CudaPlugins, BuiltinsDeclareTheirThesisFormula) {
  for (int id = 1; id <= 7; ++id) {
    const LoadedPlugin& p = registry().metric(std::to_string(id));
    EXPECT_EQ(p.gpu_formula(), uint32_t(id)) << p.name;
    EXPECT_EQ(p.metric()->param_count, gm_thesis_param_count(uint32_t(id))) << p.name;
  }
}

TEST(CudaPlugins, DeclarationsAreCheckedAndOldTablesAccepted) {
  const PluginRegistry& reg = registry();
  const PluginNote* bad = test::note_for(reg, kGpuDir + "/gmtest_gpu_bad_formula.so");
  ASSERT_NE(bad, nullptr);
  EXPECT_EQ(bad->message, "refused: metric declares GPU formula 9; known are 1..7 (GM_GPU_THESIS_M1..M7) or 0");
  const PluginNote* params = test::note_for(reg, kGpuDir + "/gmtest_gpu_bad_params.so");
  ASSERT_NE(params, nullptr);
  EXPECT_EQ(params->message, "refused: metric declares GPU formula M7, which reads 6 parameters, but has 2");
  EXPECT_EQ(reg.metric("test-gpu-m1").gpu_formula(), uint32_t(GM_GPU_THESIS_M1));
  // An ABI 1 table that ends at `score` is accepted, and what lies past it unread.
  const LoadedPlugin& old = reg.metric("test-gpu-old-table");
  EXPECT_EQ(old.abi_version, 1u);
  EXPECT_EQ(old.gpu_formula(), 0u);
}

// ---- the command line --------------------------------------------------------

TEST(CudaCli, EmulatedPlanWritesTheCpuMapsAndNamesTheBackend) {
  const std::string a = "/tmp/graspmap_cuda_cpu_" + std::to_string(getpid()),
                    b = "/tmp/graspmap_cuda_emu_" + std::to_string(getpid());
  const std::vector<std::string> common = {"plan", "--leaf", "0.02", "--metric", "2,7", "--quiet", "--formats", "ply,json"};
  std::vector<std::string> ca = common, cb = common;
  ca.insert(ca.end(), {"--out", a});
  cb.insert(cb.end(), {"--out", b, "--backend", "cuda"});
  test::CliResult r1 = test::run_cli(ca), r2 = test::run_cli(cb, "GRASPMAP_CUDA_EMULATE=1");
  ASSERT_EQ(r1.status, 0) << r1.err;
  ASSERT_EQ(r2.status, 0) << r2.err;
  for (const char* m : {"normals", "superimposition+coplanarity"}) {
    const std::string pa = test::slurp(a + "/" + m + "/map.ply"), pb = test::slurp(b + "/" + m + "/map.ply");
    ASSERT_FALSE(pa.empty());
    EXPECT_TRUE(pa == pb) << m << ": map.ply differs between cpu and cuda";
    const std::string json = test::slurp(b + "/" + m + "/grasps.json");
    EXPECT_NE(json.find("\"backend\": \"cuda\""), std::string::npos) << json.substr(0, 400);
  }
  std::system(("rm -rf " + test::quote(a) + " " + test::quote(b)).c_str());
}

TEST(CudaCli, WithoutADeviceTheRunIsRefusedInOneLine) {
  const std::string out = "/tmp/graspmap_cuda_none_" + std::to_string(getpid());
  test::CliResult r = test::run_cli({"plan", "--leaf", "0.02", "--quiet", "--backend", "cuda", "--out", out});
  if (r.status == 0) GTEST_SKIP() << "a CUDA device is usable here: tests/gpu/run.sh checks it";
  EXPECT_NE(r.status, 0);
  const bool no_device = r.err.find("graspmap: error: --backend cuda: no usable CUDA device (") != std::string::npos;
  const bool not_built = r.err.find("graspmap: error: --backend cuda: this graspmap was built without CUDA") != std::string::npos;
  EXPECT_TRUE(no_device || not_built) << r.err;
  EXPECT_EQ(cuda_built(), no_device) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  std::ifstream f(out + "/map.ply");
  EXPECT_FALSE(f.good()) << "no output may be written";
  std::system(("rm -rf " + test::quote(out)).c_str());
}

}  // namespace
