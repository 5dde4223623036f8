// Hand-computed cases of the seven thesis metrics (spec section 6), scored
// through the built-in metric plugins exactly as the engine calls them
// (PluginRegistry::discover, select_metrics with --param strings, the
// plugin's own score callback), with non-default parameters, asymmetric
// jaw sides and depth sets whose median is not their mean.
//
// Every expected value is written out below as plain arithmetic from the
// spec's formulas, with the intermediate numbers in the comments; nothing
// here calls scoring.h, so a second reading of the spec is what the shipped
// plugins are compared with. Any slip that matters (a weight and its
// complement swapped, a mean for a median, the sample instead of the
// population deviation, sides grouped by halves instead of by parity, a
// parameter routed to the wrong slot, a missing clamp) moves a value by far
// more than the 1e-12 the comparisons allow (spec section 7's tolerance).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "graspmap/metric_set.hpp"
#include "graspmap/plugin_abi.h"
#include "plugin_test_util.hpp"

using namespace graspmap;

namespace {

constexpr double kTol = 1e-12;

// One jaw ray as a test writes it.
gm_ray hit(double depth, double angle = 0, bool normal = true) {
  gm_ray r{};
  r.depth = depth;
  r.angle_deg = normal ? angle : 0;
  r.hit = 1;
  r.has_normal = normal ? 1 : 0;
  return r;
}
gm_ray no_normal(double depth = 0.01) { return hit(depth, 0, false); }
gm_ray miss() { return gm_ray{}; }

// Probe terms with their ray counts derived from the rays (left = even
// index 2p, right = odd index 2p+1: plugin_abi.h's ray order).
struct Probes {
  std::vector<gm_ray> rays;
  gm_probes p{};
  Probes(uint32_t total, uint32_t occupied, uint32_t collisions, std::vector<gm_ray> r) : rays(std::move(r)) {
    p.region_total = total;
    p.region_occupied = occupied;
    p.collisions = collisions;
    p.rays = uint32_t(rays.size());
    for (uint32_t i = 0; i < p.rays; ++i) {
      if (!rays[i].hit) continue;
      ++p.hits;
      ++(i % 2 == 0 ? p.hits_left : p.hits_right);
      if (rays[i].has_normal) ++p.hits_with_normal;
    }
    p.ray = rays.empty() ? nullptr : rays.data();
  }
};

// W = 0.1 m (M5 bins depths by d / W); P follows the ray count.
gm_metric_context context_for(const Probes& pr) {
  gm_metric_context c{};
  c.leaf = 0.01;
  c.width = 0.1;
  c.depth = 0.05;
  c.thickness = 0.01;
  c.pairs = pr.p.rays / 2;
  c.ny = c.pairs;
  c.nz = 1;
  return c;
}

// The score of `metric` (a number or name) with `params` ("name=value"),
// through the plugin's score callback, as the sweep calls it.
double score(const std::string& metric, const std::vector<std::string>& params, const Probes& pr) {
  auto sel = select_metrics(test::builtin_registry(), metric, params);
  EXPECT_EQ(sel.size(), 1u);
  const gm_metric_context ctx = context_for(pr);
  std::vector<double> scratch(2 * ctx.pairs + 2, -1.0);
  double s = -7;
  char err[256] = {0};
  EXPECT_EQ(test::score_with(*sel[0].plugin, sel[0].values.data(), &ctx, &pr.p, 1, &s, scratch.data(), err, sizeof err),
            GM_OK)
      << err;
  return s;
}

// ---- the shared box terms ------------------------------------------------
// region_total 20, region_occupied 15, collisions 2:
//   f(penalty 2.5) = 1 - 2.5 * 2 / 20 = 0.75, f(5) = 0.5, f(10) = 0
//   M1(reward 2, penalty 2.5) = (2*15 - 2.5*2) / (2*20) = 25 / 40 = 0.625
constexpr uint32_t kTotal = 20, kOcc = 15, kColl = 2;
constexpr double kF = 0.75;
constexpr double kM1 = 0.625;

// ---- M2 / M4 rays ----------------------------------------------------------
// M2: P = 4. Hits with a normal at 10, 60 and 20 degrees, on both sides; one
// hit without a normal (excluded from mu and sigma, not from the rays); four
// misses. mu = 30; squared deviations 400, 900, 100: population sigma^2 =
// 1400/3 (sigma = 21.602), sample sigma^2 = 700 would be 26.458.
Probes m2_probes(uint32_t coll = kColl) {
  return Probes(kTotal, kOcc, coll,
                {hit(0.01, 10), hit(0.02, 60), no_normal(), miss(), hit(0.03, 20), miss(), miss(), miss()});
}
const double kSigma2 = std::sqrt(1400.0 / 3.0);

// M4: P = 5. With z = 30 each hit scores (30 - phi) / 30, clamped to [-1, 1]:
//   0 -> 1, 3 -> 0.9, 6 -> 0.8, 15 -> 0.5, 45 -> -0.5, 80 -> -5/3 clamped -1,
//   no normal -> -1, 0 -> 1, two misses -> 0: sum 1.7 over 2P = 10 rays.
Probes m4_probes(uint32_t total = kTotal, uint32_t occ = kOcc, uint32_t coll = kColl) {
  return Probes(total, occ, coll,
                {hit(0.01, 0), hit(0.01, 3), hit(0.01, 6), hit(0.01, 15), hit(0.01, 45), hit(0.01, 80), no_normal(),
                 hit(0.01, 0), miss(), miss()});
}

// ---- M5 rays -------------------------------------------------------------
// P = 5, W = 0.1. Left rays (even indices) hit at depths 0.075, -, 0.004,
// 0.05 (1 - 1e-11), 0.0399; right rays (odd) at 0.0801, 0.1, -, 0.095, -.
// With B = 10 the bins (d / W * B) are:
//   left  7.5 -> 7, 0.4 -> 0, 4.9999999999 -> 5 (within 1e-9 of 5), 3.99 -> 3
//   right 8.01 -> 8, 10 -> min(9, 10) = 9, 9.5 -> 9
// left {7, 0, 5, 3}: n = 4, sorted 0 3 5 7, median (3 + 5)/2 = 4, mean 3.75,
//   |mu - m| = 0.25, sigma^2 = (3.25^2 + 3.75^2 + 1.25^2 + 0.75^2)/4 = 26.75/4
// right {8, 9, 9}: n = 3, median 9, mean 26/3, |mu - m| = 1/3,
//   sigma^2 = (1/9 + 1/9 + 4/9)/3 = 2/9 (sigma 0.471)
// hits 7 of 2P = 10.
Probes m5_probes(uint32_t total = kTotal, uint32_t occ = kOcc, uint32_t coll = kColl) {
  return Probes(total, occ, coll,
                {hit(0.075), hit(0.0801), miss(), hit(0.1), hit(0.004), miss(), hit(0.05 * (1 - 1e-11)), hit(0.095),
                 hit(0.0399), miss()});
}
const double kSigL10 = std::sqrt(26.75 / 4);  // 2.586: above sigma_s = 1.5, below 3
const double kSigR10 = std::sqrt(2.0 / 9);    // 0.471: below sigma_s = 1.5

const std::vector<std::string> kM5Params = {"penalty=2.5", "bin_steps=10", "bin_saturation=1.5",
                                            "coplanarity_weight=0.3"};
// s_left = 0.3 (1 - 0.25/10) + 0.7 * 1.5 / 2.586 = 0.69853
// s_right = 0.3 (1 - (1/3)/10) + 0.7 * 1.5 / 1.5 = 0.99
// M5 = (s_left + s_right)/2 * 7/10 * 0.75
const double kSL = 0.3 * (1 - 0.25 / 10) + 0.7 * 1.5 / kSigL10;
const double kSR = 0.3 * (1 - (1.0 / 3) / 10) + 0.7 * 1.0;
const double kM5 = (kSL + kSR) / 2 * (7.0 / 10) * kF;

const std::vector<std::string> with(std::vector<std::string> base, const std::string& kv) {
  const std::string key = kv.substr(0, kv.find('='));
  for (auto& s : base)
    if (s.substr(0, s.find('=')) == key) {
      s = kv;
      return base;
    }
  base.push_back(kv);
  return base;
}

}  // namespace

// ---------------------------------------------------------------------------
// M1 and the collision factor f

TEST(MetricHand, SuperimpositionWithRewardAndPenalty) {
  Probes pr(kTotal, kOcc, kColl, {});
  // (2*15 - 2.5*2) / (2*20) = 0.625; swapping reward and penalty would give
  // (2.5*15 - 2*2) / (2.5*20) = 0.67.
  EXPECT_NEAR(score("1", {"reward=2", "penalty=2.5"}, pr), 0.625, kTol);
  // Only the penalty changed: (1*15 - 2.5*2) / 20 = 0.5.
  EXPECT_NEAR(score("1", {"penalty=2.5"}, pr), 0.5, kTol);
  // Only the reward changed: (4*15 - 10*2) / (4*20) = 0.5; reward 0.5: (7.5 - 20)/10 < 0 -> 0.
  EXPECT_NEAR(score("superimposition", {"reward=4"}, pr), 0.5, kTol);
  EXPECT_EQ(score("1", {"reward=0.5"}, pr), 0.0);
  // Defaults: (15 - 20) / 20 < 0 -> 0; penalty 0: 15/20.
  EXPECT_EQ(score("1", {}, pr), 0.0);
  EXPECT_NEAR(score("1", {"penalty=0"}, pr), 0.75, kTol);
  // reward 0.5, penalty 0.25, 16 / 9 / 4: (4.5 - 1) / 8 = 0.4375.
  EXPECT_NEAR(score("1", {"reward=0.5", "penalty=0.25"}, Probes(16, 9, 4, {})), 0.4375, kTol);
  // No region: 0 whatever else.
  EXPECT_EQ(score("1", {"penalty=0"}, Probes(0, 0, 0, {})), 0.0);
}

TEST(MetricHand, CollisionFactorThroughEveryRayMetric) {
  // The same rays with 0, 2 and 6 collisions of 20 at penalty 2.5:
  // f = 1, 0.75, 1 - 15/20 = 0.25; with penalty 10 and 2 collisions f = 0.
  // M4 with z = 30 is 1.7/10 * f.
  for (const auto& [coll, f] : std::vector<std::pair<uint32_t, double>>{{0, 1.0}, {2, 0.75}, {6, 0.25}})
    EXPECT_NEAR(score("4", {"penalty=2.5", "zero_crossing=30"}, m4_probes(kTotal, kOcc, coll)), 0.17 * f, kTol)
        << coll;
  EXPECT_EQ(score("4", {"zero_crossing=30"}, m4_probes()), 0.0);
  // No region: f = 1 without collisions, 0 with (spec section 5).
  EXPECT_NEAR(score("4", {"penalty=2.5", "zero_crossing=30"}, m4_probes(0, 0, 0)), 0.17, kTol);
  EXPECT_EQ(score("4", {"penalty=0", "zero_crossing=30"}, m4_probes(0, 0, 1)), 0.0);
  EXPECT_NEAR(score("5", kM5Params, m5_probes(0, 0, 0)), (kSL + kSR) / 2 * 0.7, kTol);
  EXPECT_EQ(score("5", with(kM5Params, "penalty=0"), m5_probes(0, 0, 1)), 0.0);
  EXPECT_NEAR(score("2", {"penalty=0", "normal_weight=0.3", "angle_saturation=8"}, m2_probes(0)),
              (0.3 * (1 - 30.0 / 90) + 0.7 * 8 / kSigma2) * (3.0 / 8), kTol);
}

// ---------------------------------------------------------------------------
// M2, M3

TEST(MetricHand, NormalsWithWeightAndSaturation) {
  const Probes pr = m2_probes();
  // w = 0.3, sigma_s = 8: s = 0.3 (1 - 30/90) + 0.7 * 8 / 21.602 = 0.2 + 0.2592;
  // times hits_with_normal / 2P = 3/8 and f = 0.75.
  const double s = 0.3 * (1 - 30.0 / 90) + 0.7 * 8 / kSigma2;
  EXPECT_NEAR(score("2", {"penalty=2.5", "normal_weight=0.3", "angle_saturation=8"}, pr), s * (3.0 / 8) * kF, kTol);
  // The weight alone changed, w = 0.9: 0.9 * 2/3 + 0.1 * 8 / 21.602.
  EXPECT_NEAR(score("2", {"penalty=2.5", "normal_weight=0.9", "angle_saturation=8"}, pr),
              (0.9 * (2.0 / 3) + 0.1 * 8 / kSigma2) * (3.0 / 8) * kF, kTol);
  // The saturation alone changed, 25 > sigma: the spread term saturates at 1.
  EXPECT_NEAR(score("2", {"penalty=2.5", "normal_weight=0.3", "angle_saturation=25"}, pr),
              (0.3 * (2.0 / 3) + 0.7 * 1) * (3.0 / 8) * kF, kTol);
  // The penalty alone changed, 5: f = 0.5.
  EXPECT_NEAR(score("normals", {"penalty=5", "normal_weight=0.3", "angle_saturation=8"}, pr), s * (3.0 / 8) * 0.5,
              kTol);
  // Defaults but no collision (f = 1): w = 0.5, sigma_s = 10.
  EXPECT_NEAR(score("2", {}, m2_probes(0)), (0.5 * (2.0 / 3) + 0.5 * 10 / kSigma2) * (3.0 / 8), kTol);
  // Two hits only, 30 and 34 degrees (and a hit without a normal): mu 32,
  // sigma 2 < sigma_s = 5: s = 0.8 (1 - 32/90) + 0.2; hits_with_normal 2 of 2P = 4.
  const Probes two(kTotal, kOcc, 0, {hit(0.01, 30), no_normal(), miss(), hit(0.01, 34)});
  EXPECT_NEAR(score("2", {"normal_weight=0.8", "angle_saturation=5"}, two), (0.8 * (1 - 32.0 / 90) + 0.2) * 0.5,
              kTol);
  // Hits, but none with a normal: 0.
  const Probes none(kTotal, kOcc, 0, {no_normal(), no_normal(), miss(), miss()});
  EXPECT_EQ(score("2", {"normal_weight=0.3"}, none), 0.0);
}

TEST(MetricHand, SuperimpositionPlusNormalsWeightsM1ByA) {
  const Probes pr = m2_probes();
  const std::vector<std::string> params = {"reward=2", "penalty=2.5", "normal_weight=0.3", "angle_saturation=8",
                                           "m1_weight=0.6"};
  const double m2 = (0.3 * (1 - 30.0 / 90) + 0.7 * 8 / kSigma2) * (3.0 / 8) * kF;  // 0.12916
  // 0.6 * 0.625 + 0.4 * 0.12916 = 0.42666; swapped weights would give 0.3275.
  EXPECT_NEAR(score("3", params, pr), 0.6 * kM1 + 0.4 * m2, kTol);
  // a = 0.2 (and nothing else changed).
  EXPECT_NEAR(score("3", with(params, "m1_weight=0.2"), pr), 0.2 * kM1 + 0.8 * m2, kTol);
  // a = 1 and a = 0: each part alone.
  EXPECT_NEAR(score("superimposition+normals", with(params, "m1_weight=1"), pr), kM1, kTol);
  EXPECT_NEAR(score("3", with(params, "m1_weight=0"), pr), m2, kTol);
  // The normal weight reaches M2 (0.9 instead of 0.3), the reward only M1 (4: M1 = (60 - 5)/80).
  const double m2w = (0.9 * (2.0 / 3) + 0.1 * 8 / kSigma2) * (3.0 / 8) * kF;
  EXPECT_NEAR(score("3", with(params, "normal_weight=0.9"), pr), 0.6 * kM1 + 0.4 * m2w, kTol);
  EXPECT_NEAR(score("3", with(params, "reward=4"), pr), 0.6 * (55.0 / 80) + 0.4 * m2, kTol);
  EXPECT_NEAR(score("3", with(params, "angle_saturation=25"), pr),
              0.6 * kM1 + 0.4 * (0.3 * (2.0 / 3) + 0.7) * (3.0 / 8) * kF, kTol);
  // The penalty reaches both: 5 -> M1 = (30 - 10)/40 = 0.5, f = 0.5.
  EXPECT_NEAR(score("3", with(params, "penalty=5"), pr), 0.6 * 0.5 + 0.4 * m2 / kF * 0.5, kTol);
}

// ---------------------------------------------------------------------------
// M4, M6

TEST(MetricHand, AntipodalZeroCrossingAndClamps) {
  const Probes pr = m4_probes();
  // z = 30: sum 1.7 (the 80 degree hit clamped to -1, unclamped it would be
  // -5/3), over 10 rays, times f = 0.75.
  EXPECT_NEAR(score("4", {"penalty=2.5", "zero_crossing=30"}, pr), 1.7 / 10 * kF, kTol);
  // z = 60: 1 + 0.95 + 0.9 + 0.75 + 0.25 - 1/3 - 1 + 1 (nothing clamped).
  EXPECT_NEAR(score("4", {"penalty=2.5", "zero_crossing=60"}, pr),
              (1 + 0.95 + 0.9 + 0.75 + 0.25 - 1.0 / 3 - 1 + 1) / 10 * kF, kTol);
  // z = 90 (its largest valid value): (90 - phi)/90.
  EXPECT_NEAR(score("antipodal", {"penalty=2.5", "zero_crossing=90"}, pr),
              (1 + 87.0 / 90 + 84.0 / 90 + 75.0 / 90 + 45.0 / 90 + 10.0 / 90 - 1 + 1) / 10 * kF, kTol);
  // Default z = 45: 1 + 42/45 + 39/45 + 30/45 + 0 + (-35/45) - 1 + 1.
  EXPECT_NEAR(score("4", {"penalty=2.5"}, pr), (1 + 42.0 / 45 + 39.0 / 45 + 30.0 / 45 - 35.0 / 45) / 10 * kF, kTol);
  // A negative sum is clamped to 0: 5 degrees and two hits without a normal,
  // z = 10: 0.5 - 1 - 1 < 0.
  const Probes bad(kTotal, kOcc, 0, {hit(0.01, 5), no_normal(), no_normal(), miss()});
  EXPECT_EQ(score("4", {"zero_crossing=10"}, bad), 0.0);
  // Every ray square: 1 (not above).
  const Probes best(kTotal, kOcc, 0, {hit(0.01, 0), hit(0.02, 0), hit(0.03, 0), hit(0.04, 0)});
  EXPECT_EQ(score("4", {"zero_crossing=20"}, best), 1.0);
}

TEST(MetricHand, SuperimpositionPlusAntipodalWeightsM1ByA) {
  const Probes pr = m4_probes();
  const std::vector<std::string> params = {"reward=2", "penalty=2.5", "zero_crossing=30", "m1_weight=0.6"};
  // 0.6 * 0.625 + 0.4 * 0.1275 = 0.426; swapped: 0.4 * 0.625 + 0.6 * 0.1275 = 0.3265.
  EXPECT_NEAR(score("6", params, pr), 0.6 * kM1 + 0.4 * (1.7 / 10 * kF), kTol);
  EXPECT_NEAR(score("6", with(params, "m1_weight=0.15"), pr), 0.15 * kM1 + 0.85 * (1.7 / 10 * kF), kTol);
  EXPECT_NEAR(score("superimposition+antipodal", with(params, "zero_crossing=60"), pr),
              0.6 * kM1 + 0.4 * ((1 + 0.95 + 0.9 + 0.75 + 0.25 - 1.0 / 3 - 1 + 1) / 10 * kF), kTol);
  EXPECT_NEAR(score("6", with(params, "reward=4"), pr), 0.6 * (55.0 / 80) + 0.4 * (1.7 / 10 * kF), kTol);
  // The composite takes the clamped M1: occupied 2 of 20, 3 collisions at
  // penalty 2.5 -> M1 raw (2 - 7.5)/20 < 0 -> 0; f = 1 - 7.5/20 = 0.625.
  // M6 = 0.6 * 0 + 0.4 * (1.7/10 * 0.625) = 0.0425 (the raw M1 would make it 0).
  EXPECT_NEAR(score("6", {"reward=1", "penalty=2.5", "zero_crossing=30", "m1_weight=0.6"}, m4_probes(20, 2, 3)),
              0.4 * (1.7 / 10 * 0.625), kTol);
}

// ---------------------------------------------------------------------------
// M5, M7

TEST(MetricHand, CoplanarityAsymmetricSidesMedianNotMean) {
  const Probes pr = m5_probes();
  // s_left = 0.69853 (not saturated, median 4 against mean 3.75),
  // s_right = 0.99 (saturated, median 9 against mean 8.667).
  EXPECT_NEAR(score("5", kM5Params, pr), kM5, kTol);
  EXPECT_NEAR(kM5, 0.44324, 1e-5);  // the arithmetic above, as a number
}

TEST(MetricHand, CoplanarityEachParameterAlone) {
  const Probes pr = m5_probes();
  // penalty 5: f = 0.5.
  EXPECT_NEAR(score("5", with(kM5Params, "penalty=5"), pr), (kSL + kSR) / 2 * 0.7 * 0.5, kTol);
  // coplanarity_weight 0.8:
  //   s_left = 0.8 * 0.975 + 0.2 * 1.5/2.586, s_right = 0.8 * (1 - 1/30) + 0.2.
  EXPECT_NEAR(score("5", with(kM5Params, "coplanarity_weight=0.8"), pr),
              ((0.8 * 0.975 + 0.2 * 1.5 / kSigL10) + (0.8 * (1 - 1.0 / 30) + 0.2)) / 2 * 0.7 * kF, kTol);
  // bin_saturation 3: now the left side saturates too (2.586 < 3).
  EXPECT_NEAR(score("5", with(kM5Params, "bin_saturation=3"), pr),
              ((0.3 * 0.975 + 0.7) + (0.3 * (1 - 1.0 / 30) + 0.7)) / 2 * 0.7 * kF, kTol);
  // bin_saturation 0.25: neither saturates: right 0.7 * 0.25 / 0.471.
  EXPECT_NEAR(score("5", with(kM5Params, "bin_saturation=0.25"), pr),
              ((0.3 * 0.975 + 0.7 * 0.25 / kSigL10) + (0.3 * (1 - 1.0 / 30) + 0.7 * 0.25 / kSigR10)) / 2 * 0.7 * kF,
              kTol);
  // bin_steps 20: bins left 15, 0 (0.8), 10 (9.9999999998, within 1e-9), 7
  // (7.98); right 16 (16.02), 19 (20 -> B - 1), 19 (19).
  //   left sorted 0 7 10 15: median 8.5, mean 8, |mu - m| / B = 0.5/20,
  //     sigma^2 = (49 + 64 + 4 + 1)/4 = 29.5
  //   right 16 19 19: median 19, mean 18, |mu - m| / B = 1/20,
  //     sigma^2 = (4 + 1 + 1)/3 = 2: sigma 1.414 < 1.5, saturated
  EXPECT_NEAR(score("5", with(kM5Params, "bin_steps=20"), pr),
              ((0.3 * (1 - 0.5 / 20) + 0.7 * 1.5 / std::sqrt(29.5)) + (0.3 * (1 - 1.0 / 20) + 0.7)) / 2 * 0.7 * kF,
              kTol);
  // bin_steps 3: left 2 (2.25), 0 (0.12), 1 (1.4999999), 1 (1.197); right 2
  // (2.403), 2 (3 -> B - 1), 2 (2.85).
  //   left sorted 0 1 1 2: median 1, mean 1, sigma^2 = (1 + 1 + 0 + 0)/4 = 0.5
  //   right 2 2 2: median = mean, sigma 0.
  EXPECT_NEAR(score("5", with(kM5Params, "bin_steps=3"), pr),
              ((0.3 * 1 + 0.7 * 1.5 / 1.5) + (0.3 + 0.7)) / 2 * 0.7 * kF, kTol);
  // Defaults (penalty 10 gives f = 0): 0.
  EXPECT_EQ(score("5", {}, pr), 0.0);
  // Defaults without collisions: B = 100, sigma_s = 5, w = 0.5.
  //   left bins 75, 4, 50 (49.999999999 within 1e-9), 39 (39.9): sorted 4 39 50 75,
  //     median 44.5, mean 42, sigma^2 = (33^2 + 38^2 + 8^2 + 3^2)/4 = 2606/4
  //   right 80 (80.1), 99 (100 -> B - 1), 95 (95, or 94.99999999999999 snapped):
  //     sorted 80 95 99, median 95, mean 274/3, sigma^2 = ((274/3-80)^2 + (95-274/3)^2 + (99-274/3)^2)/3
  const double mr = 274.0 / 3;
  const double sr2 = ((mr - 80) * (mr - 80) + (95 - mr) * (95 - mr) + (99 - mr) * (99 - mr)) / 3;
  EXPECT_NEAR(score("5", {}, m5_probes(kTotal, kOcc, 0)),
              ((0.5 * (1 - 2.5 / 100) + 0.5 * 5 / std::sqrt(2606.0 / 4)) +
               (0.5 * (1 - (95 - mr) / 100) + 0.5 * 5 / std::sqrt(sr2))) /
                  2 * 0.7,
              kTol);
}

TEST(MetricHand, CoplanarityMediansOfOddEvenAndTiedSides) {
  // B = 10, sigma_s = 1.5, w = 0.3, penalty 2.5 (f = 0.75); P = 6.
  // Left (even rays), unsorted: bins 9 (0.0999), 1 (0.012), 2 (0.029), 8 (0.081),
  //   1 (0.015), 0 (0.0): n = 6, sorted 0 1 1 2 8 9, median (1 + 2)/2 = 1.5,
  //   mean 21/6 = 3.5, sigma^2 = (30.25 + 6.25 + 6.25 + 2.25 + 20.25 + 12.25)/6 = 77.5/6
  // Right (odd rays): bins 4 (0.04 or 0.0399999.. snapped), 4 (0.0449), 6 (0.06001), miss,
  //   4 (0.041), miss: n = 4, sorted 4 4 4 6, median 4, mean 4.5,
  //   sigma^2 = (0.25 * 3 + 2.25)/4 = 0.75 (sigma 0.866 < 1.5)
  const Probes pr(kTotal, kOcc, kColl,
                  {hit(0.0999), hit(0.04), hit(0.012), hit(0.0449), hit(0.029), hit(0.06001), hit(0.081), miss(),
                   hit(0.015), hit(0.041), hit(0.0), miss()});
  const double sl = 0.3 * (1 - 2.0 / 10) + 0.7 * 1.5 / std::sqrt(77.5 / 6);
  const double sr = 0.3 * (1 - 0.5 / 10) + 0.7;
  EXPECT_NEAR(score("5", kM5Params, pr), (sl + sr) / 2 * (10.0 / 12) * kF, kTol);

  // One side without hits scores 0; a side with one hit has sigma 0 and
  // median = mean: 1. P = 3, left all misses, right one hit: (0 + 1)/2 * 1/6.
  const Probes one(kTotal, kOcc, kColl, {miss(), miss(), miss(), hit(0.033), miss(), miss()});
  EXPECT_NEAR(score("5", kM5Params, one), (0 + 1.0) / 2 * (1.0 / 6) * kF, kTol);
  // The same hit on the left: the same score (the sides are symmetric in M5).
  const Probes one_l(kTotal, kOcc, kColl, {miss(), miss(), hit(0.033), miss(), miss(), miss()});
  EXPECT_NEAR(score("5", kM5Params, one_l), (0 + 1.0) / 2 * (1.0 / 6) * kF, kTol);

  // Bin edges: 0.0299999 is bin 2 (2.99999 is not within 1e-9 of 3),
  // 0.03 (1 - 1e-11) is bin 3 (within 1e-9). Left {2, 3}: median = mean 2.5,
  // sigma 0.5; right {3, 3}: sigma 0.
  const Probes edges(kTotal, kOcc, 0, {hit(0.03 * (1 - 1e-6)), hit(0.03 * (1 - 1e-11)), hit(0.03 * (1 - 1e-11)),
                                       hit(0.03 * (1 - 1e-11))});
  // Both sides saturate and median = mean: s = 1 on each side -> 1 * 4/4 * 1.
  EXPECT_NEAR(score("5", kM5Params, edges), 1.0, kTol);
  // With sigma_s = 0.1 the left spread shows: 0.3 + 0.7 * 0.1/0.5; the right
  // still scores 1 (sigma 0).
  EXPECT_NEAR(score("5", with(kM5Params, "bin_saturation=0.1"), edges), ((0.3 + 0.7 * 0.1 / 0.5) + 1.0) / 2, kTol);
  // The left side alone ({2, 3}), the right without hits (0): hits 2 of 4.
  const Probes edges2(kTotal, kOcc, 0, {hit(0.03 * (1 - 1e-6)), miss(), hit(0.03 * (1 - 1e-11)), miss()});
  EXPECT_NEAR(score("5", with(kM5Params, "bin_saturation=0.1"), edges2), ((0.3 + 0.7 * 0.1 / 0.5) + 0) / 2 * 0.5,
              kTol);
}

TEST(MetricHand, SuperimpositionPlusCoplanarityWeightsM1ByA) {
  const Probes pr = m5_probes();
  const std::vector<std::string> params = {"reward=2",           "penalty=2.5",           "bin_steps=10",
                                           "bin_saturation=1.5", "coplanarity_weight=0.3", "m1_weight=0.6"};
  // 0.6 * 0.625 + 0.4 * 0.44324 = 0.55230; swapped weights: 0.4 * 0.625 + 0.6 * 0.44324 = 0.51594.
  EXPECT_NEAR(score("7", params, pr), 0.6 * kM1 + 0.4 * kM5, kTol);
  EXPECT_NEAR(score("superimposition+coplanarity", with(params, "m1_weight=0.25"), pr), 0.25 * kM1 + 0.75 * kM5,
              kTol);
  // Each parameter reaches its formula: the reward only M1, the penalty both,
  // the bin parameters and the coplanarity weight only M5.
  EXPECT_NEAR(score("7", with(params, "reward=4"), pr), 0.6 * (55.0 / 80) + 0.4 * kM5, kTol);
  EXPECT_NEAR(score("7", with(params, "penalty=5"), pr), 0.6 * 0.5 + 0.4 * ((kSL + kSR) / 2 * 0.7 * 0.5), kTol);
  EXPECT_NEAR(score("7", with(params, "bin_saturation=3"), pr),
              0.6 * kM1 + 0.4 * (((0.3 * 0.975 + 0.7) + (0.3 * (1 - 1.0 / 30) + 0.7)) / 2 * 0.7 * kF), kTol);
  EXPECT_NEAR(score("7", with(params, "coplanarity_weight=0.8"), pr),
              0.6 * kM1 + 0.4 * (((0.8 * 0.975 + 0.2 * 1.5 / kSigL10) + (0.8 * (1 - 1.0 / 30) + 0.2)) / 2 * 0.7 * kF),
              kTol);
  EXPECT_NEAR(score("7", with(params, "bin_steps=3"), pr), 0.6 * kM1 + 0.4 * (1.0 * 0.7 * kF), kTol);
  // The clamped M1 again: raw (2*2 - 2.5*3)/(2*20) < 0 -> 0; f = 0.625.
  EXPECT_NEAR(score("7", params, m5_probes(20, 2, 3)), 0.4 * ((kSL + kSR) / 2 * 0.7 * 0.625), kTol);
}

// ---------------------------------------------------------------------------
// A second, plain implementation of spec section 6 (std::vector, std::sort,
// written from the spec's words, not from scoring.h) against every plugin
// on random probe sets and random parameters: the hand cases above fix the
// arithmetic, this sweeps the branches (saturated or not, clamps, empty
// sides, odd and even counts, ties from a coarse bin count).

namespace {

struct Params {
  double reward, penalty, nw, asat, z, B, bsat, cw, a;
};

double spec_f(const gm_probes& p, double penalty) {
  if (p.region_total == 0) return p.collisions == 0 ? 1 : 0;
  return std::max(0.0, 1 - penalty * p.collisions / double(p.region_total));
}
double spec_clamp(double v) { return std::min(1.0, std::max(0.0, v)); }
double spec_m1(const gm_probes& p, const Params& q) {
  if (p.region_total == 0) return 0;
  return spec_clamp((q.reward * p.region_occupied - q.penalty * p.collisions) / (q.reward * p.region_total));
}
double spec_m2(const gm_probes& p, const Params& q) {
  std::vector<double> phi;
  for (uint32_t r = 0; r < p.rays; ++r)
    if (p.ray[r].hit && p.ray[r].has_normal) phi.push_back(p.ray[r].angle_deg);
  if (phi.empty()) return 0;
  double mu = 0, var = 0;
  for (double v : phi) mu += v;
  mu /= phi.size();
  for (double v : phi) var += (v - mu) * (v - mu);
  const double sigma = std::sqrt(var / phi.size());
  const double s = q.nw * (1 - mu / 90) + (1 - q.nw) * q.asat / std::max(sigma, q.asat);
  return spec_clamp(s * (double(phi.size()) / p.rays) * spec_f(p, q.penalty));
}
double spec_m4(const gm_probes& p, const Params& q) {
  double sum = 0;
  for (uint32_t r = 0; r < p.rays; ++r) {
    if (!p.ray[r].hit) continue;
    sum += p.ray[r].has_normal ? std::min(1.0, std::max(-1.0, (q.z - p.ray[r].angle_deg) / q.z)) : -1.0;
  }
  return spec_clamp(sum / p.rays * spec_f(p, q.penalty));
}
double spec_bin(double d, double W, double B) {
  double x = d / W * B;
  const double n = std::round(x);
  if (std::fabs(x - n) <= 1e-9) x = n;
  return std::min(B - 1, std::floor(x));
}
double spec_side(const gm_probes& p, int side, double W, const Params& q) {
  std::vector<double> b;
  for (uint32_t r = 0; r < p.rays; ++r)
    if (int(r % 2) == side && p.ray[r].hit) b.push_back(spec_bin(p.ray[r].depth, W, q.B));
  if (b.empty()) return 0;
  double mu = 0, var = 0;
  for (double v : b) mu += v;
  mu /= b.size();
  for (double v : b) var += (v - mu) * (v - mu);
  const double sigma = std::sqrt(var / b.size());
  std::sort(b.begin(), b.end());
  const size_t n = b.size();
  const double med = n % 2 ? b[n / 2] : (b[n / 2 - 1] + b[n / 2]) / 2;
  return q.cw * (1 - std::fabs(mu - med) / q.B) + (1 - q.cw) * q.bsat / std::max(sigma, q.bsat);
}
double spec_m5(const gm_probes& p, double W, const Params& q) {
  const double s = (spec_side(p, 0, W, q) + spec_side(p, 1, W, q)) / 2;
  return spec_clamp(s * (double(p.hits) / p.rays) * spec_f(p, q.penalty));
}

std::string num(double v) {
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace

TEST(MetricHand, PluginsMatchASecondImplementationOnRandomProbes) {
  std::mt19937 rng(20261220);
  std::uniform_real_distribution<double> u(0, 1);
  int cases = 0;
  for (int t = 0; t < 400; ++t) {
    const uint32_t P = 1 + rng() % 7;
    std::vector<gm_ray> rays(2 * P);
    for (auto& r : rays) {
      const double w = u(rng);
      if (w < 0.25) continue;  // miss
      // Depths on a coarse grid of W/40 now and then, for ties and bin edges.
      const double d = (rng() % 3 == 0) ? 0.1 * double(rng() % 41) / 40 : 0.1 * u(rng);
      r = w < 0.35 ? no_normal(d) : hit(d, 90 * u(rng) * u(rng));
    }
    const uint32_t total = rng() % 40, occ = total ? rng() % (total + 1) : 0, coll = rng() % 6;
    const Probes pr(total, occ, coll, rays);
    Params q{0.2 + 3 * u(rng), (rng() % 4 == 0) ? 0.0 : 4 * u(rng), u(rng), 1 + 30 * u(rng),
             1 + 89 * u(rng), double(1 + rng() % 30), 0.2 + 6 * u(rng), u(rng), u(rng)};
    const std::string R = "reward=" + num(q.reward), Pe = "penalty=" + num(q.penalty),
                      NW = "normal_weight=" + num(q.nw), AS = "angle_saturation=" + num(q.asat),
                      Z = "zero_crossing=" + num(q.z), B = "bin_steps=" + num(q.B), BS = "bin_saturation=" + num(q.bsat),
                      CW = "coplanarity_weight=" + num(q.cw), A = "m1_weight=" + num(q.a);
    const double m1 = spec_m1(pr.p, q), m2 = spec_m2(pr.p, q), m4 = spec_m4(pr.p, q), m5 = spec_m5(pr.p, 0.1, q);
    ASSERT_NEAR(score("1", {R, Pe}, pr), m1, kTol) << t;
    ASSERT_NEAR(score("2", {Pe, NW, AS}, pr), m2, kTol) << t;
    ASSERT_NEAR(score("3", {R, Pe, NW, AS, A}, pr), spec_clamp(q.a * m1 + (1 - q.a) * m2), kTol) << t;
    ASSERT_NEAR(score("4", {Pe, Z}, pr), m4, kTol) << t;
    ASSERT_NEAR(score("5", {Pe, B, BS, CW}, pr), m5, kTol) << t;
    ASSERT_NEAR(score("6", {R, Pe, Z, A}, pr), spec_clamp(q.a * m1 + (1 - q.a) * m4), kTol) << t;
    ASSERT_NEAR(score("7", {R, Pe, B, BS, CW, A}, pr), spec_clamp(q.a * m1 + (1 - q.a) * m5), kTol) << t;
    ++cases;
  }
  EXPECT_EQ(cases, 400);
}
