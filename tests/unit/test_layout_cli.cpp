// `--layout` and `--max-memory` as a user runs them: dense and sparse give
// byte-identical map.ply and grasps.json (but for engine, run and seconds),
// auto picks sparse when the dense grid does not fit the budget, and a
// budget neither layout fits is refused with both estimates, writing nothing.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <nlohmann/json.hpp>

#include "graspmap/grid_layout.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/io/builtin_shapes.hpp"
#include "graspmap/target.hpp"
#include "run_cli.hpp"

using namespace graspmap;
using ojson = nlohmann::ordered_json;

namespace {

// The boom and array with a bounding box 20 m long and 2 m wide, mostly empty.
const char* kBoom = "builtin:boom-array:20:2:0.2";

// grasps.json without the fields that may differ between layouts, as text.
std::string comparable_json(const std::string& path) {
  ojson j = ojson::parse(test::slurp(path));
  j.erase("engine");
  j.erase("run");
  j.erase("seconds");
  return j.dump(2);
}

std::string layout_of(const std::string& path) {
  return ojson::parse(test::slurp(path))["engine"]["grid"]["layout"].get<std::string>();
}

// The estimates the command computes for `target` at leaf `h` with a preset.
LayoutPlan plan_of(const std::string& target, double h, const std::string& gripper) {
  VoxelSet set = io::voxelize(io::builtin_shape(target), h);
  return plan_layout(set, grid_margin(gripper_preset(gripper, h), h, 0), GridLayout::Auto, 0);
}

}  // namespace

TEST(LayoutCli, DenseAndSparseGiveIdenticalOutputs) {
  struct Case {
    const char* target;
    const char* leaf;
  };
  for (const Case& c : {Case{"builtin:satellite", "0.02"}, Case{kBoom, "0.01"}}) {
    std::string d = test::temp_dir();
    for (const char* layout : {"dense", "sparse"}) {
      auto r = test::run_cli({"plan", "--target", c.target, "--leaf", c.leaf, "--gripper", "simple", "--metric", "1,7",
                              "--layout", layout, "--formats", "ply,json", "--threads", "2", "--out",
                              d + "/" + layout});
      ASSERT_EQ(r.status, 0) << c.target << " " << layout << ": " << r.err;
      EXPECT_NE(r.out.find(std::string("layout ") + layout), std::string::npos) << r.out;
    }
    for (const char* metric : {"/superimposition", "/superimposition+coplanarity"}) {
      const std::string a = d + "/dense" + metric, b = d + "/sparse" + metric;
      const std::string ply = test::slurp(a + "/map.ply");
      ASSERT_GT(ply.size(), 1000u) << a;
      EXPECT_TRUE(ply == test::slurp(b + "/map.ply")) << c.target << metric;
      EXPECT_EQ(comparable_json(a + "/grasps.json"), comparable_json(b + "/grasps.json")) << c.target << metric;
      EXPECT_EQ(layout_of(a + "/grasps.json"), "dense");
      EXPECT_EQ(layout_of(b + "/grasps.json"), "sparse");
    }
  }
}

TEST(LayoutCli, AutoPicksSparseWhenDenseDoesNotFitTheBudget) {
  const LayoutPlan p = plan_of(kBoom, 0.01, "simple");
  ASSERT_GT(p.dense_need, 10 * p.sparse_need);  // the point of the target
  std::string d = test::temp_dir();
  const std::vector<std::string> base = {"plan", "--target", kBoom, "--leaf", "0.01", "--gripper", "simple",
                                         "--roi", "20", "-1", "-1", "21", "1", "1", "--formats", "json"};
  auto with = [&](const std::string& budget, const std::string& out) {
    std::vector<std::string> a = base;
    a.insert(a.end(), {"--max-memory", budget, "--out", out});
    return test::run_cli(a);
  };
  auto r = with(std::to_string(p.dense_need - 1), d + "/sparse");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("layout sparse (auto)"), std::string::npos) << r.out;
  EXPECT_EQ(layout_of(d + "/sparse/grasps.json"), "sparse");
  ojson g = ojson::parse(test::slurp(d + "/sparse/grasps.json"))["engine"]["grid"];
  EXPECT_EQ(g["dense_need_bytes"].get<uint64_t>(), p.dense_need);
  EXPECT_EQ(g["sparse_need_bytes"].get<uint64_t>(), p.sparse_need);
  EXPECT_EQ(g["memory_budget_bytes"].get<uint64_t>(), p.dense_need - 1);
  r = with(std::to_string(p.dense_need), d + "/dense");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(layout_of(d + "/dense/grasps.json"), "dense");

  // Neither fits: one line with both estimates, exit 1, nothing written.
  r = with(std::to_string(p.sparse_need - 1), d + "/none");
  EXPECT_EQ(r.status, 1);
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find(format_bytes(p.dense_need) + " dense or " + format_bytes(p.sparse_need) + " sparse"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("--max-memory"), std::string::npos) << r.err;
  struct stat st;
  EXPECT_NE(::stat((d + "/none").c_str(), &st), 0) << "a refused run created its output folder";

  // A forced layout that does not fit is refused the same way.
  std::vector<std::string> a = base;
  a.insert(a.end(), {"--layout", "dense", "--max-memory", "1M", "--out", d + "/forced"});
  r = test::run_cli(a);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("--layout dense"), std::string::npos) << r.err;

  // Malformed budgets are a malformed command line.
  a = base;
  a.insert(a.end(), {"--max-memory", "lots", "--out", d + "/bad"});
  EXPECT_EQ(test::run_cli(a).status, 2);
}

TEST(LayoutCli, InfoReportsBothLayouts) {
  auto r = test::run_cli({"info", kBoom, "--gripper", "simple", "--layout", "sparse"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("layout        sparse: dense"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("bricks of 64x8x8 voxels"), std::string::npos) << r.out;
}
