// The score formulas of spec section 6 on probes built by hand, directly and
// through the seven built-in metric plugins.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "graspmap/metric_set.hpp"
#include "graspmap/plugin_host.hpp"
#include "graspmap/scoring.h"
#include "plugin_test_util.hpp"

using namespace graspmap;

namespace {

// total 20, occupied 12, 1 collision; four rays (P = 2): left 0 hits at depth
// 0.02 with a 10 degree contact, right 1 hits at 0.05 with 20 degrees, left 2
// hits at ~0.03 without a normal, right 3 misses. W = 0.1.
struct HandProbes {
  gm_ray rays[4];
  gm_probes p;
  HandProbes() {
    rays[0] = gm_ray{0.02, 10, 1, 1, {}, 0};
    rays[1] = gm_ray{0.05, 20, 1, 1, {}, 0};
    rays[2] = gm_ray{0.03 - 1e-13, 0, 1, 0, {}, 0};
    rays[3] = gm_ray{0, 0, 0, 0, {}, 0};
    p = gm_probes{20, 12, 1, 4, 3, 2, 1, 2, rays};
  }
};

const gm_metric_context kCtx{0.01, 0.1, 0.02, 0.01, 2, 2, 1};

}  // namespace

TEST(Formulas, HandComputedValues) {
  HandProbes h;
  double scratch[8];
  EXPECT_DOUBLE_EQ(gm_collision_factor(&h.p, 10), 0.5);
  EXPECT_DOUBLE_EQ(gm_m1(&h.p, 1, 10), (12.0 - 10.0) / 20.0);
  // M2: mu 15, sigma 5 -> s = 0.5 (1 - 15/90) + 0.5 * 10/10; times 2/4 and f.
  EXPECT_NEAR(gm_m2(&h.p, 10, 0.5, 10), (0.5 * (1 - 15.0 / 90) + 0.5) * 0.5 * 0.5, 1e-15);
  // M4: (35/45 + 25/45 - 1 + 0) / 4 * f.
  EXPECT_NEAR(gm_m4(&h.p, 10, 45), (35.0 / 45 + 25.0 / 45 - 1) / 4 * 0.5, 1e-15);
  // M5: left bins {20, 30} (30 - 1e-11 counts as 30), right {50}: both sides 1.
  EXPECT_DOUBLE_EQ(gm_m5(&h.p, 0.1, 10, 100, 5, 0.5, scratch), 1.0 * 0.75 * 0.5);
  EXPECT_DOUBLE_EQ(gm_composite(0.5, 0.1, 0.375), 0.2375);
}

TEST(Formulas, EdgeCases) {
  gm_probes empty{0, 0, 0, 0, 0, 0, 0, 0, nullptr};
  EXPECT_EQ(gm_m1(&empty, 1, 10), 0.0);                    // no region: 0
  EXPECT_EQ(gm_collision_factor(&empty, 10), 1.0);         // no region, no collision: 1
  empty.collisions = 1;
  EXPECT_EQ(gm_collision_factor(&empty, 10), 0.0);         // no region, collisions: 0
  gm_probes heavy{10, 10, 50, 0, 0, 0, 0, 0, nullptr};
  EXPECT_EQ(gm_m1(&heavy, 1, 10), 0.0);                    // clamped at 0
  EXPECT_EQ(gm_collision_factor(&heavy, 10), 0.0);
  EXPECT_EQ(gm_depth_bin(0.1, 0.1, 100), 99.0);            // d = W: the last bin
  EXPECT_EQ(gm_depth_bin(0.0, 0.1, 100), 0.0);
  EXPECT_EQ(gm_depth_bin(0.0299999999999, 0.1, 100), 30.0);  // within 1e-9 of 30
  EXPECT_EQ(gm_depth_bin(0.0299, 0.1, 100), 29.0);
  // Perfect antipodal contacts on every ray, no collision: M4 = 1.
  gm_ray r[2] = {{0.01, 0, 1, 1, {}, 0}, {0.01, 0, 1, 1, {}, 0}};
  gm_probes ok{4, 4, 0, 2, 2, 1, 1, 2, r};
  EXPECT_EQ(gm_m4(&ok, 10, 45), 1.0);
  EXPECT_EQ(gm_m2(&ok, 10, 0.5, 10), 1.0);  // mu 0, sigma 0 -> s = 1
}

TEST(MetricPlugins, SevenBuiltInsMatchTheFormulas) {
  PluginRegistry reg;
  reg.discover({});
  HandProbes h;
  double scratch[8];
  const double m1 = gm_m1(&h.p, 1, 10), m2 = gm_m2(&h.p, 10, 0.5, 10), m4 = gm_m4(&h.p, 10, 45),
               m5 = gm_m5(&h.p, 0.1, 10, 100, 5, 0.5, scratch);
  const std::map<int, double> want = {{1, m1}, {2, m2}, {3, 0.5 * m1 + 0.5 * m2}, {4, m4},
                                      {5, m5}, {6, 0.5 * m1 + 0.5 * m4}, {7, 0.5 * m1 + 0.5 * m5}};
  for (const auto& [id, value] : want) {
    auto sel = select_metrics(reg, std::to_string(id), {});
    ASSERT_EQ(sel.size(), 1u);
    double s = -1;
    char err[128];
    ASSERT_EQ(graspmap::test::score_with(*sel[0].plugin, sel[0].values.data(), &kCtx, &h.p, 1, &s, scratch, err,
                                         sizeof err),
              GM_OK);
    EXPECT_EQ(s, gm_clamp01(value)) << "metric " << id;
  }
  // Selected by name too; superimposition alone never asks for rays.
  auto m = select_metrics(reg, "superimposition", {});
  EXPECT_EQ(m[0].id, 1);
  EXPECT_EQ(metric_needs(m) & (GM_NEEDS_RAYS | GM_NEEDS_NORMALS), 0u);
  EXPECT_NE(metric_needs(select_metrics(reg, "7", {})) & GM_NEEDS_RAYS, 0u);
}

TEST(MetricParams, DefaultsOverridesAndRefusals) {
  PluginRegistry reg;
  reg.discover({});
  auto m = select_metrics(reg, "1,5,7", {"penalty=3", "bin_steps=50"});
  ASSERT_EQ(m.size(), 3u);
  for (const auto& s : m)
    for (const auto& kv : s.params()) {
      if (kv.first == "penalty") {
        EXPECT_EQ(kv.second, 3.0);
      } else if (kv.first == "bin_steps") {
        EXPECT_EQ(kv.second, 50.0);
      } else if (kv.first == "reward") {
        EXPECT_EQ(kv.second, 1.0);
      }
    }
  auto expect_error = [&](const std::string& metric, const std::string& param, const char* needle) {
    try {
      select_metrics(reg, metric, {param});
      ADD_FAILURE() << param << " was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error("7", "zero_crossing=30", "unknown parameter 'zero_crossing'");
  expect_error("7", "bin_steps=2.5", "integer");
  expect_error("7", "bin_steps=0", ">= 1");
  expect_error("4", "zero_crossing=0", "> 0");
  expect_error("4", "zero_crossing=91", "<= 90");
  expect_error("7", "m1_weight=1.5", "<= 1");
  expect_error("1", "reward=0", "> 0");
  expect_error("1", "penalty=-1", ">= 0");
  expect_error("1", "penalty=abc", "not a finite number");
  expect_error("1", "penalty=nan", "not a finite number");
  expect_error("1", "penalty", "name=value");
  EXPECT_THROW(select_metrics(reg, "99", {}), std::runtime_error);
  EXPECT_THROW(select_metrics(reg, "1,1", {}), std::runtime_error);
}
