// Whole sweeps on analytic shapes whose answers follow from the spec by hand,
// through the real metric plugins, and determinism across thread counts.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "graspmap/metric_set.hpp"
#include "graspmap/sweep.hpp"
#include "graspmap/target.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

struct Mapped {
  PreparedTarget t;
  std::vector<SelectedMetric> metrics;
  SweepResult r;
};

std::unique_ptr<Mapped> map_of(VoxelSet set, const Gripper& g, const std::string& metrics,
                               int threads = 2, uint32_t rolls = 4) {
  static PluginRegistry reg = [] {
    PluginRegistry r;
    r.discover({});
    return r;
  }();
  auto m = std::make_unique<Mapped>();
  m->metrics = select_metrics(reg, metrics, {});
  m->t = prepare_target(std::move(set), g, 0, NormalParams{}, threads);
  std::vector<uint32_t> all(m->t.surface.voxels.size());
  for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
  ProbeSetup st = make_probe_setup(g, m->t.leaf, metric_needs(m->metrics));
  SweepOptions o;
  o.rolls = rolls;
  o.threads = threads;
  m->r = run_sweep(m->t.grid, m->t.surface, st, m->metrics, all, o);
  return m;
}

}  // namespace

TEST(AnalyticMaps, SlabWiderThanTheJawsScoresZeroOnItsFaces) {
  const double h = 0.0835 / 8;
  // 0.6 x 0.6 x 0.2 m: far wider and thicker than the 8.35 cm opening.
  auto m = map_of(test::voxels_where(h, {-40, -40, -20}, {40, 40, 20},
                                     [](const Vec3& p) {
                                       return std::fabs(p.x) < 0.3 && std::fabs(p.y) < 0.3 && std::fabs(p.z) < 0.1;
                                     }),
                  gripper_preset("robotiq-2f85", h), "1,7");
  size_t face = 0;
  for (size_t v = 0; v < m->r.voxels.size(); ++v) {
    Vec3 c = voxel_centre(m->t.surface.voxels[m->r.voxels[v]], h);
    // Voxels of the big faces at least the gripper's reach from every edge.
    if (std::fabs(c.z) < 0.09 || std::fabs(c.x) > 0.3 - 0.16 || std::fabs(c.y) > 0.3 - 0.16) continue;
    ++face;
    for (uint32_t k = 0; k < 4; ++k) {
      ASSERT_EQ(m->r.scores[0][v * 4 + k], 0.0) << "superimposition at " << c.x << " " << c.y << " " << c.z;
      ASSERT_EQ(m->r.scores[1][v * 4 + k], 0.0) << "metric 7";
    }
  }
  EXPECT_GT(face, 100u);
}

TEST(AnalyticMaps, RodNarrowerThanTheJawsIsGraspedAcross) {
  const double h = 0.0835 / 16;
  const double radius = 0.015;  // 3 cm rod, 8.35 cm opening
  auto m = map_of(test::voxels_where(h, {-6, -6, -70}, {6, 6, 70},
                                     [&](const Vec3& p) {
                                       return p.x * p.x + p.y * p.y <= radius * radius && std::fabs(p.z) < 0.35;
                                     }),
                  gripper_preset("robotiq-2f85", h), "1,7");
  const Surface& s = m->t.surface;
  double best = 0;
  uint64_t best_c = 0;
  size_t side = 0, positive = 0;
  for (size_t v = 0; v < m->r.voxels.size(); ++v) {
    Vec3 c = voxel_centre(s.voxels[m->r.voxels[v]], h);
    if (std::fabs(c.z) > 0.2) continue;  // the side, away from the ends
    ++side;
    double mv = 0;
    for (uint32_t k = 0; k < 4; ++k) {
      mv = std::max(mv, m->r.scores[1][v * 4 + k]);
      if (m->r.scores[1][v * 4 + k] > best) best = m->r.scores[1][v * 4 + k], best_c = v * 4 + k;
    }
    if (mv > 0) ++positive;
    EXPECT_GT(*std::max_element(&m->r.scores[0][v * 4], &m->r.scores[0][v * 4 + 4]), 0.0);
  }
  EXPECT_GT(side, 50u);
  EXPECT_EQ(positive, side);  // every side voxel has a positive map value
  EXPECT_GT(best, 0.3);
  // Best grasps on the side (the end caps are grasped end-on, legitimately).
  std::vector<double> side_scores = m->r.scores[1];
  for (size_t v = 0; v < m->r.voxels.size(); ++v)
    if (std::fabs(voxel_centre(s.voxels[m->r.voxels[v]], h).z) > 0.2)
      for (uint32_t k = 0; k < 4; ++k) side_scores[v * 4 + k] = 0;
  std::vector<Grasp> g = best_grasps(m->r, side_scores, s, h, 0, 5, 0.0835 / 2);
  ASSERT_FALSE(g.empty());
  for (const Grasp& x : g) {
    EXPECT_LT(std::fabs(x.frame.x.z), 0.3) << "closing direction runs along the rod";
    EXPECT_LT(std::fabs(x.frame.y.z), 0.3) << "approach runs along the rod";
  }
  (void)best_c;
}

TEST(AnalyticMaps, IdenticalBitsForAnyThreadCount) {
  const double h = 0.0835 / 8;
  auto shape = [&] {
    return test::voxels_where(h, {-20, -20, -20}, {20, 20, 20}, [](const Vec3& p) {
      return (p.x * p.x + p.y * p.y + p.z * p.z < 0.15 * 0.15) ||
             (std::fabs(p.x) < 0.02 && std::fabs(p.y) < 0.2 && std::fabs(p.z) < 0.05);
    });
  };
  auto a = map_of(shape(), gripper_preset("robotiq-2f85", h), "1,2,4,7", 1);
  for (int threads : {2, 3, 8}) {
    auto b = map_of(shape(), gripper_preset("robotiq-2f85", h), "1,2,4,7", threads);
    ASSERT_EQ(a->t.surface.normals.size(), b->t.surface.normals.size());
    EXPECT_EQ(std::memcmp(a->t.surface.normals.data(), b->t.surface.normals.data(),
                          a->t.surface.normals.size() * sizeof(Vec3)), 0);
    for (size_t m = 0; m < 4; ++m)
      EXPECT_EQ(std::memcmp(a->r.scores[m].data(), b->r.scores[m].data(), a->r.scores[m].size() * 8), 0)
          << threads << " threads, metric " << m;
    for (size_t c = 0; c < a->r.terms.size(); ++c) ASSERT_TRUE(a->r.terms[c] == b->r.terms[c]);
  }
}

TEST(AnalyticMaps, BestGraspsOrderAndSuppression) {
  SweepResult r;
  r.rolls = 2;
  r.voxels = {0, 1, 2};
  Surface s;
  s.voxels = {{0, 0, 0}, {1, 0, 0}, {10, 0, 0}};
  s.normals.assign(3, Vec3{0, 0, 1});
  // Voxel 1 roll 0 ties voxel 0 roll 1: voxel order wins; voxel 1 lies 1 cm
  // from voxel 0, inside the 2 cm radius, so it is suppressed.
  std::vector<double> sc = {0.5, 0.9, 0.9, 0.1, 0.0, 0.7};
  auto g = best_grasps(r, sc, s, 0.01, 0, 10, 0.02);
  ASSERT_EQ(g.size(), 2u);
  EXPECT_EQ(g[0].candidate, 1u);
  EXPECT_EQ(g[1].candidate, 5u);
  auto one = best_grasps(r, sc, s, 0.01, 0, 1, 0.02);
  EXPECT_EQ(one.size(), 1u);
  // A zero score is never reported.
  std::vector<double> zero(6, 0.0);
  EXPECT_TRUE(best_grasps(r, zero, s, 0.01, 0, 10, 0.02).empty());
  MapValues mv = reduce_map(sc, 2);
  EXPECT_EQ(mv.best_roll[1], 0u);  // 0.9 vs 0.1
  std::vector<double> tie = {0.3, 0.3};
  EXPECT_EQ(reduce_map(tie, 2).best_roll[0], 0u);  // lowest roll on ties
}

// Many tied scores and a suppression radius of 40.5 voxels: the walk runs
// far past the first sorted piece; the grasps are the ones a stable sort of
// every candidate, then the greedy suppression over voxel centres, keep.
TEST(AnalyticMaps, BestGraspsEqualAWholeStableSortFarIntoTheOrder) {
  const double h = 0.01, radius = 0.405;
  const uint32_t rolls = 3, top_k = 60, n = 4000;
  SweepResult r;
  r.rolls = rolls;
  Surface s;
  for (uint32_t v = 0; v < n; ++v) {
    r.voxels.push_back(v);
    s.voxels.push_back({int32_t(v), 0, 0});
  }
  s.normals.assign(n, Vec3{0, 0, 1});
  // 0 to 0.75 on the first half, an eighth of that on the second: many
  // ties, some zeros, and half the grasps below every score of the first half.
  std::vector<double> sc(size_t(n) * rolls);
  uint64_t x = 12345;
  for (size_t c = 0; c < sc.size(); ++c) {
    x = x * 6364136223846793005ull + 1442695040888963407ull;
    sc[c] = double((x >> 33) % 7) / 8.0 * (c / rolls < n / 2 ? 1.0 : 0.125);
  }
  std::vector<uint64_t> order(sc.size());
  for (uint64_t c = 0; c < order.size(); ++c) order[c] = c;
  std::stable_sort(order.begin(), order.end(), [&](uint64_t a, uint64_t b) { return sc[a] > sc[b]; });
  std::vector<uint64_t> want;
  for (uint64_t c : order) {
    if (want.size() == top_k || sc[c] <= 0) break;
    bool near = false;
    for (uint64_t w : want) near = near || std::fabs(double(c / rolls) - double(w / rolls)) * h <= radius;
    if (!near) want.push_back(c);
  }
  const std::vector<Grasp> got = best_grasps(r, sc, s, h, 0, top_k, radius);
  ASSERT_EQ(got.size(), want.size());
  ASSERT_GT(want.size(), 40u);
  for (size_t g = 0; g < want.size(); ++g) EXPECT_EQ(got[g].candidate, want[g]) << "grasp " << g;
  // The last kept candidate lies past the first piece the walk sorts.
  size_t at = 0;
  while (order[at] != want.back()) ++at;
  EXPECT_GT(at, size_t(64) * top_k + 1024);
}

TEST(Resolution, GuardRefusesAndWarns) {
  Gripper g = gripper_preset("robotiq-2f85", 0.01);
  EXPECT_THROW(check_resolution(0.08, g), std::runtime_error);
  try {
    check_resolution(0.05, g);
    FAIL();
  } catch (const std::runtime_error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("0.05"), std::string::npos) << m;
    EXPECT_NE(m.find("0.04175"), std::string::npos) << m;
  }
  EXPECT_TRUE(check_resolution(0.005, g).empty());
  auto w = check_resolution(0.02, g);  // > W/6 and > T
  EXPECT_EQ(w.size(), 2u);
}
