// The score floor (score_floor.hpp): the collision cap at which every
// selected score is settled, and the sweep that stops there. The maps must
// be the same bits as with every term counted.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "graspmap/io/builtin_shapes.hpp"
#include "graspmap/metric_set.hpp"
#include "graspmap/score_floor.hpp"
#include "graspmap/scoring.h"
#include "graspmap/sweep.hpp"
#include "graspmap/target.hpp"
#include "plugin_test_util.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

PluginRegistry& registry() { return test::builtin_registry(); }

gm_probes terms(uint32_t total, uint32_t occ, uint32_t coll) {
  gm_probes p{};
  p.region_total = total;
  p.region_occupied = occ;
  p.collisions = coll;
  return p;
}

}  // namespace

TEST(ScoreFloor, CapIsTheFirstCountThatSettlesEveryScore) {
  // M1 with reward 1, penalty 10: settled once 10 c >= occupied; M7 also
  // needs f = 0, 10 c >= total.
  const ScoreFloor m1(select_metrics(registry(), "1", {}));
  const ScoreFloor m7(select_metrics(registry(), "7", {}));
  const ScoreFloor odd(select_metrics(registry(), "1", {"reward=3", "penalty=0.7"}));
  ASSERT_TRUE(m1.active());
  ASSERT_TRUE(m7.active());
  for (uint32_t total : {0u, 1u, 7u, 36u, 61u, 500u})
    for (uint32_t occ = 0; occ <= total; occ += total / 7 + 1) {
      const uint32_t c1 = m1.cap(total, occ), c7 = m7.cap(total, occ), co = odd.cap(total, occ);
      // Exactly the first count at which the formulas are 0 ...
      auto m1_at = [&](uint32_t c, double r, double p) {
        gm_probes t = terms(total, occ, c);
        return gm_m1(&t, r, p);
      };
      auto f_at = [&](uint32_t c) {
        gm_probes t = terms(total, occ, c);
        return gm_collision_factor(&t, 10);
      };
      for (uint32_t c : {c1, c1 + 1, c1 + 9}) EXPECT_EQ(m1_at(c, 1, 10), 0.0) << total << " " << occ;
      if (c1 > 0) {
        EXPECT_GT(m1_at(c1 - 1, 1, 10), 0.0) << total << " " << occ;
      }
      for (uint32_t c : {co, co + 1}) EXPECT_EQ(m1_at(c, 3, 0.7), 0.0) << total << " " << occ;
      if (co > 0) {
        EXPECT_GT(m1_at(co - 1, 3, 0.7), 0.0) << total << " " << occ;
      }
      EXPECT_EQ(f_at(c7), 0.0);
      EXPECT_EQ(m1_at(c7, 1, 10), 0.0);
      if (c7 > 0) {
        EXPECT_TRUE(f_at(c7 - 1) > 0 || m1_at(c7 - 1, 1, 10) > 0) << total << " " << occ;
      }
      EXPECT_GE(c7, c1);
    }
  // By hand: occupied 25 needs 3 collisions for M1; total 36 needs 4 for f.
  EXPECT_EQ(m1.cap(36, 25), 3u);
  EXPECT_EQ(m7.cap(36, 25), 4u);
  EXPECT_EQ(m1.cap(36, 0), 0u);
}

TEST(ScoreFloor, OffWhereNoCountSettlesTheScore) {
  // A metric without a thesis formula switches it off for the whole run.
  EXPECT_FALSE(ScoreFloor(std::vector<SelectedMetric>{}).active());
  std::vector<SelectedMetric> user = select_metrics(registry(), "1", {});
  user[0].gpu_formula = GM_GPU_NONE;
  EXPECT_FALSE(ScoreFloor(user).active());
  EXPECT_EQ(ScoreFloor(user).cap(10, 5), ScoreFloor::kNone);
  // Penalty 0: collisions never settle anything (but no occupied voxel does).
  const ScoreFloor free_body(select_metrics(registry(), "1,7", {"penalty=0"}));
  EXPECT_EQ(free_body.cap(36, 25), ScoreFloor::kNone);
  EXPECT_TRUE(ScoreFloor(select_metrics(registry(), "1,2,3,4,5,6,7", {})).active());
}

TEST(ScoreFloor, Metric4SettlesWhereTheCollisionFactorIsZero) {
  // M4 alone needs f = 0 (penalty c >= total): with penalty 4, total 36
  // needs 9 collisions, and a region of 0 voxels 1. With M1 also selected,
  // the larger of the two caps.
  const ScoreFloor m4(select_metrics(registry(), "4", {"penalty=4"}));
  ASSERT_TRUE(m4.active());
  EXPECT_EQ(m4.cap(36, 25), 9u);
  EXPECT_EQ(m4.cap(36, 0), 9u);
  EXPECT_EQ(m4.cap(0, 0), 1u);
  const ScoreFloor m14(select_metrics(registry(), "1,4", {"penalty=4", "reward=2"}));
  EXPECT_EQ(m14.cap(36, 25), 13u);  // M1: 2 * 25 - 4 c <= 0 from c = 13
  EXPECT_EQ(m14.cap(36, 10), 9u);
  EXPECT_EQ(ScoreFloor(select_metrics(registry(), "4", {"penalty=0"})).cap(36, 25), ScoreFloor::kNone);
}

// The sweep with the floor against the sweep with every term: the scores
// are the same bits for every metric that has a floor, settled candidates
// occur, and their terms are the exact region counts and a lower bound of
// the collisions.
TEST(ScoreFloor, SweepScoresAreTheBitsOfEveryTermCounted) {
  struct Case {
    const char* name;
    VoxelSet set;
    const char* gripper;
  };
  const double h8 = 0.0835 / 8, h16 = 0.0835 / 16;
  std::vector<Case> cases;
  cases.push_back({"satellite W/8", io::voxelize(io::builtin_shape("builtin:satellite"), h8), "robotiq-2f85"});
  cases.push_back({"ball and plate W/16",
                   test::voxels_where(h16, {-24, -24, -24}, {24, 24, 24},
                                      [](const Vec3& p) {
                                        return p.x * p.x + p.y * p.y + p.z * p.z < 0.08 * 0.08 ||
                                               (std::fabs(p.x) < 0.02 && std::fabs(p.y) < 0.12 && std::fabs(p.z) < 0.03);
                                      }),
                   "robotiq-2f85"});
  cases.push_back({"box W/8 simple", io::voxelize(io::builtin_shape("builtin:box:0.3x0.2x0.1"), h8), "simple"});
  for (Case& c : cases) {
    const Gripper g = gripper_preset(c.gripper, c.set.leaf);
    PreparedTarget t = prepare_target(std::move(c.set), g, 0, NormalParams{}, 2);
    std::vector<uint32_t> voxels;
    for (uint32_t i = 0; i < t.surface.voxels.size(); i += (c.name[0] == 's' ? 5 : 1)) voxels.push_back(i);
    const std::vector<std::pair<std::string, std::vector<std::string>>> runs = {
        {"1", {}}, {"2", {}}, {"3", {}}, {"4", {}}, {"5", {}}, {"6", {}}, {"7", {}}, {"1,5,7", {}},
        {"1,7", {"penalty=25", "reward=1.5"}}, {"4,6", {"penalty=3", "zero_crossing=30"}}};
    for (const auto& [list, params] : runs) {
      const std::vector<SelectedMetric> metrics = select_metrics(registry(), list, params);
      SCOPED_TRACE(std::string(c.name) + ", metrics " + list + (params.empty() ? "" : ", " + params[0]));
      const ProbeSetup st = make_probe_setup(g, t.leaf, metric_needs(metrics));
      SweepOptions o;
      o.threads = 2;
      const SweepResult floored = run_sweep(t.grid, t.surface, st, metrics, voxels, o);
      o.exact_terms = true;
      const SweepResult exact = run_sweep(t.grid, t.surface, st, metrics, voxels, o);
      ASSERT_TRUE(exact.settled.empty());
      ASSERT_EQ(floored.settled.size(), exact.terms.size());
      for (size_t m = 0; m < metrics.size(); ++m)
        ASSERT_EQ(std::memcmp(floored.scores[m].data(), exact.scores[m].data(), exact.scores[m].size() * 8), 0)
            << metrics[m].name;
      uint64_t settled = 0;
      for (size_t q = 0; q < exact.terms.size(); ++q) {
        const ProbeTerms &a = floored.terms[q], &b = exact.terms[q];
        if (!floored.settled[q]) {
          ASSERT_TRUE(a == b) << "candidate " << q;
          continue;
        }
        ++settled;
        ASSERT_EQ(a.region_total, b.region_total) << q;
        ASSERT_EQ(a.region_occupied, b.region_occupied) << q;
        ASSERT_LE(a.collisions, b.collisions) << q;
        for (size_t m = 0; m < metrics.size(); ++m) ASSERT_EQ(exact.scores[m][q], 0.0) << q;
      }
      // A low penalty settles fewer candidates (4,6 with penalty 3: about 1 %).
      EXPECT_GT(settled, exact.terms.size() / (list == std::string("4,6") ? 200 : 10));
      EXPECT_LT(settled, exact.terms.size());
    }
  }
}

TEST(ScoreFloor, Metric4FlooredHoldsNoNegativeZero) {
  const double h = 0.0835 / 8;
  const Gripper g = gripper_preset("robotiq-2f85", h);
  PreparedTarget t =
      prepare_target(io::voxelize(io::builtin_shape("builtin:box:0.3x0.2x0.1"), h), g, 0, NormalParams{}, 2);
  std::vector<uint32_t> voxels(t.surface.voxels.size());
  for (uint32_t i = 0; i < voxels.size(); ++i) voxels[i] = i;
  const std::vector<SelectedMetric> metrics = select_metrics(registry(), "4", {});
  const ProbeSetup st = make_probe_setup(g, t.leaf, metric_needs(metrics));
  SweepOptions o;
  const SweepResult r = run_sweep(t.grid, t.surface, st, metrics, voxels, o);
  o.exact_terms = true;
  const SweepResult e = run_sweep(t.grid, t.surface, st, metrics, voxels, o);
  ASSERT_EQ(r.settled.size(), e.terms.size());
  // With f = 0, M4's formula gives -0.0 or +0.0 by the sign of the rays'
  // sum; the host writes either as +0.0 (checked_scores), so a settled
  // candidate's +0.0 from unwalked rays is the same bits.
  gm_ray rays[2] = {};
  rays[0].hit = rays[1].hit = 1;  // two hits without a normal: a sum of -2
  gm_probes p{};
  p.region_total = 10;
  p.collisions = 10;  // f = max(0, 1 - 10 * 10 / 10) = 0
  p.rays = 2;
  p.hits = 2;
  p.ray = rays;
  const double m4 = gm_m4(&p, 10, 45);
  EXPECT_TRUE(m4 == 0.0 && std::signbit(m4));
  size_t settled = 0;
  for (size_t q = 0; q < e.terms.size(); ++q) {
    EXPECT_FALSE(r.scores[0][q] == 0.0 && std::signbit(r.scores[0][q]));
    EXPECT_FALSE(e.scores[0][q] == 0.0 && std::signbit(e.scores[0][q]));
    settled += r.settled[q];
  }
  EXPECT_EQ(std::memcmp(r.scores[0].data(), e.scores[0].data(), e.scores[0].size() * 8), 0);
  EXPECT_GT(settled, e.terms.size() / 10);
}
