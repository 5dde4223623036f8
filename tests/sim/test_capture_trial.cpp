// Capture trials whose physics is obvious: a rod narrower than
// the opening held across its middle, a slab thicker than the opening, a
// bar held at its centre of mass against one held near an end; and the
// same results for any thread count or candidate list.
#include <gtest/gtest.h>

#include <time.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspmap/core/cancel.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/sim/trial_runner.hpp"
#include "sim_test_shapes.hpp"

namespace graspmap::sim {
namespace {

constexpr double kLeaf = 0.005;

double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

void print(const char* what, const TrialResult& r) {
  std::printf("%s: success %d failure '%s' held %.4f\n", what, int(r.success), failure_name(r.failure), r.held);
  for (const DisturbanceTest& t : r.tests)
    std::printf("  %s %s %.4g / %.4g\n", t.torque ? "torque" : "force", axis_name(t.axis), t.reached, t.limit);
}

TrialProtocol protocol_with_mass(double kg) {
  TrialProtocol p;
  p.mass = kg;
  return p;
}

// A 3 x 3 x 20 cm rod along z, its centre at (1.5, 1.5, 10) cm.
VoxelSet rod() { return test::block_target(kLeaf, 0, 0, 0, 6, 6, 40); }

TEST(CaptureTrial, RodNarrowerThanTheJawsHeldAcrossItsMiddleSucceeds) {
  const Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  const TrialRunner runner(rod(), g, protocol_with_mass(2));
  const auto r = runner.run({test::frame_centred_on({0.015, 0.015, 0.1}, g.depth)}, 1);
  print("rod", r[0]);
  EXPECT_TRUE(r[0].success);
  EXPECT_EQ(r[0].failure, TrialFailure::none);
  EXPECT_EQ(r[0].held, 1.0);
}

// MuJoCo's soft contacts let a held body creep in proportion to load / mass:
// the same rod at the default density (36 g) slips under loads its friction
// holds (reported, not asserted: it is the protocol's limit, not a bug).
TEST(CaptureTrial, RodAtTheDefaultDensityReportsItsLoads) {
  const Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  const TrialRunner runner(rod(), g, TrialProtocol{});
  std::printf("rod mass %g kg\n", runner.mass_properties().mass);
  const auto r = runner.run({test::frame_centred_on({0.015, 0.015, 0.1}, g.depth)}, 1);
  print("rod at 200 kg/m^3", r[0]);
  EXPECT_GT(r[0].held, 0.5);
}

TEST(CaptureTrial, ZeroJawForceNeverSucceeds) {
  const Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  TrialProtocol p = protocol_with_mass(2);
  p.grip_force = 1e-6;
  const TrialRunner runner(rod(), g, p);
  const auto r = runner.run({test::frame_centred_on({0.015, 0.015, 0.1}, g.depth)}, 1);
  EXPECT_FALSE(r[0].success);
  EXPECT_NE(r[0].failure, TrialFailure::none);
}

TEST(CaptureTrial, SlabThickerThanTheOpeningCollides) {
  const Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  // 12 cm along the closing axis against an opening of 8.35 cm.
  const VoxelSet slab = test::block_target(kLeaf, 0, 0, 0, 24, 10, 40);
  const TrialRunner runner(slab, g, protocol_with_mass(2));
  const auto r = runner.run({test::frame_centred_on({0.06, 0.025, 0.1}, g.depth)}, 1);
  EXPECT_FALSE(r[0].success);
  EXPECT_EQ(r[0].failure, TrialFailure::collision);
  EXPECT_EQ(r[0].held, 0.0);
}

// robotiq-2f85's pads are 8 mm thick: placed inside a solid block of 1 cm
// voxels with the grid's phase, they lie between voxel centres. Buried in
// the material they collide all the same (else they would lock the block
// and "hold" every disturbance).
TEST(CaptureTrial, PadsThinnerThanAVoxelBuriedInTheMaterialCollide) {
  const double leaf = 0.01;
  const Gripper g = gripper_preset("robotiq-2f85", leaf);
  const TrialRunner runner(test::block_target(leaf, 0, 0, 0, 20, 20, 20), g, protocol_with_mass(2));
  // The origin on the centre of the -y face's voxel (10, 0, 10), approaching +y into the block.
  const auto r = runner.run({{{0.105, 0.005, 0.105}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, 1);
  EXPECT_EQ(r[0].failure, TrialFailure::collision);
  EXPECT_FALSE(r[0].success);
}

// yumi's palm is one voxel thick: sunk into a block's top two layers, a
// voxel centre lies on each of its faces and none inside it, while the
// jaws rest on the top layer. Buried in the material, it collides.
TEST(CaptureTrial, APalmOneVoxelThickBuriedInTheMaterialCollides) {
  const double leaf = 0.01;
  const Gripper g = gripper_preset("yumi", leaf);
  const TrialRunner runner(test::block_target(leaf, 0, 0, 0, 20, 20, 20), g, protocol_with_mass(2));
  // The origin on the centre of the top (+y) layer's voxel (10, 19, 10), the region above the block.
  const auto r = runner.run({{{0.105, 0.195, 0.105}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}}, 1);
  EXPECT_EQ(r[0].failure, TrialFailure::collision);
}

double torque_reached(const TrialResult& r) {
  double sum = 0;
  for (const DisturbanceTest& t : r.tests) sum += t.torque ? t.reached : 0;
  return sum;
}

TEST(CaptureTrial, BarHeldAtItsCentreOfMassReachesMoreTorqueThanNearAnEnd) {
  const Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  // 3 x 3 x 60 cm along z: its centre of mass at z = 0.3 m.
  const VoxelSet bar = test::block_target(kLeaf, 0, 0, 0, 6, 6, 120);
  const TrialRunner runner(bar, g, protocol_with_mass(2));
  const auto r = runner.run({test::frame_centred_on({0.015, 0.015, 0.3}, g.depth),
                             test::frame_centred_on({0.015, 0.015, 0.03}, g.depth)}, 1);
  print("bar at centre", r[0]);
  print("bar near end", r[1]);
  EXPECT_GT(torque_reached(r[0]), torque_reached(r[1]));
  EXPECT_GT(r[0].held, r[1].held);
}

// The built-in satellite's grapple bar (3 cm square rail on two standoffs,
// 8 cm off the bus's +x face) at 1 cm, with the bus as a solid block.
VoxelSet grapple_bar_on_bus() {
  VoxelSet s;
  s.leaf = 0.01;
  test::add_block(s, -50, -50, -60, 50, 50, 60);  // bus
  test::add_block(s, 58, 18, -35, 61, 21, 15);    // bar
  test::add_block(s, 50, 18, -35, 58, 21, -32);   // standoffs
  test::add_block(s, 50, 18, 12, 58, 21, 15);
  return s;
}

// Approach along -x onto the bar, closing along y, the bar along the binormal.
std::vector<Frame> grapple_bar_candidates(double depth) {
  std::vector<Frame> c;
  for (double z : {-0.2, -0.1, 0.0, 0.05})
    c.push_back({{0.595 + depth / 2, 0.195, z}, {0, 1, 0}, {-1, 0, 0}, {0, 0, 1}});
  return c;
}

TEST(CaptureTrial, TrialsPerSecondOnASatelliteCrop) {
  const Gripper g = gripper_preset("robotiq-2f85", 0.01);
  const VoxelSet target = grapple_bar_on_bus();
  const TrialRunner runner(target, g, TrialProtocol{});
  const std::vector<Frame> candidates = grapple_bar_candidates(g.depth);
  const VoxelRuns voxels(target);
  for (const Frame& f : candidates)
    std::printf("crop boxes %zu\n", trial_geometry(voxels, 0.01, f, g, runner.crop_radius()).boxes.size());
  // CPU time of this thread: the machine may be shared, and one thread runs every trial.
  const double start = thread_cpu_seconds();
  const auto r = runner.run(candidates, 1);
  const double seconds = thread_cpu_seconds() - start;
  std::printf("satellite mass %g kg: %.2f trials per CPU second on one thread\n", runner.mass_properties().mass,
              double(candidates.size()) / seconds);
  for (const TrialResult& t : r) print("grapple bar", t);
  RecordProperty("trials_per_cpu_second", std::to_string(double(candidates.size()) / seconds));
  for (const TrialResult& t : r) EXPECT_TRUE(t.success);
}

// The placement accepts voxel cubes reaching less than h/2 into a body box:
// yumi closing across the grapple bar's diagonal starts with the cubes'
// corners a few mm inside both jaws. MuJoCo resolves such overlaps at a
// speed of about depth / time constant whatever the mass; unrelieved, that
// kick left the 240 kg target spinning, and every test failed at 13% of its
// limit. Relieved, the bar holds nearly all of them.
TEST(CaptureTrial, OverlapsThePlacementToleratesDoNotKickTheTarget) {
  const Gripper g = gripper_preset("yumi", 0.01);
  const TrialRunner runner(grapple_bar_on_bus(), g, TrialProtocol{});
  const double c = std::sqrt(0.5);
  const Frame diagonal{{0.605, 0.195, -0.255}, {0, c, -c}, {-1, 0, 0}, {0, c, c}};
  const auto r = runner.run({diagonal}, 1);
  print("yumi across the bar's diagonal", r[0]);
  EXPECT_GT(r[0].held, 0.9);
}

void expect_same(const TrialResult& a, const TrialResult& b) {
  EXPECT_EQ(a.success, b.success);
  EXPECT_EQ(a.failure, b.failure);
  EXPECT_EQ(a.held, b.held);
  for (int t = 0; t < kDisturbanceTests; ++t) EXPECT_EQ(a.tests[t].reached, b.tests[t].reached) << t;
}

// A bar with candidates that hold, slip, collide and miss, each with its own crop.
std::vector<Frame> mixed_candidates(double depth) {
  return {test::frame_centred_on({0.015, 0.015, 0.3}, depth), test::frame_centred_on({0.015, 0.015, 0.03}, depth),
          {{0.015, 0.015 - depth / 2, 0.45}, {0, 0, 1}, {0, 1, 0}, {-1, 0, 0}},  // closing along the bar
          test::frame_centred_on({0.015 + 0.08, 0.015, 0.2}, depth)};           // beside it
}

TEST(CaptureTrial, IdenticalForOneAndTwoThreads) {
  const Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  const TrialRunner runner(test::block_target(kLeaf, 0, 0, 0, 6, 6, 120), g, protocol_with_mass(2));
  const std::vector<Frame> c = mixed_candidates(g.depth);
  const auto one = runner.run(c, 1), two = runner.run(c, 2);
  ASSERT_EQ(one.size(), c.size());
  ASSERT_EQ(two.size(), c.size());
  EXPECT_EQ(one[0].failure, TrialFailure::none);
  EXPECT_EQ(one[1].failure, TrialFailure::slipped);
  EXPECT_EQ(one[2].failure, TrialFailure::collision);
  EXPECT_EQ(one[3].failure, TrialFailure::no_contact);
  for (size_t i = 0; i < c.size(); ++i) expect_same(one[i], two[i]);
}

// The scene reserves as many target boxes as the list's largest crop; a
// trial must not depend on how many it did not use.
TEST(CaptureTrial, ATrialDoesNotDependOnTheOtherCandidates) {
  const Gripper g = gripper_preset("robotiq-2f85", 0.01);
  const VoxelSet target = grapple_bar_on_bus();
  const TrialRunner runner(target, g, TrialProtocol{});
  const Frame bar = grapple_bar_candidates(g.depth)[1];
  // Closing on nothing 1 cm off the bus's face: a crop of more of the bus.
  const Frame off_face{{0.5 + g.depth + 0.01, -0.2, 0.0}, {0, 1, 0}, {-1, 0, 0}, {0, 0, 1}};
  const VoxelRuns voxels(target);
  ASSERT_GT(trial_geometry(voxels, 0.01, off_face, g, runner.crop_radius()).boxes.size(),
            trial_geometry(voxels, 0.01, bar, g, runner.crop_radius()).boxes.size());
  const auto alone = runner.run({bar}, 1), with_more = runner.run({off_face, bar}, 1);
  EXPECT_EQ(with_more[0].failure, TrialFailure::no_contact);
  expect_same(alone[0], with_more[1]);
}

TEST(CaptureTrial, ReportsProgressAndStopsWhenCancelled) {
  const Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  const TrialRunner runner(rod(), g, protocol_with_mass(2));
  const std::vector<Frame> c(3, test::frame_centred_on({0.015, 0.015, 0.1}, g.depth));
  TrialRunOptions o;
  o.threads = 1;
  std::vector<size_t> seen;
  o.progress = [&](size_t done, size_t total) {
    EXPECT_EQ(total, 3u);
    seen.push_back(done);
  };
  runner.run(c, o);
  EXPECT_EQ(seen, (std::vector<size_t>{1, 2, 3}));
  const std::atomic<bool> stop{true};
  o.cancel = &stop;
  EXPECT_THROW(runner.run(c, o), Interrupted);
}

TEST(CaptureTrial, BadInputIsOneLine) {
  const Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  Gripper no_jaws = g;
  no_jaws.body = {g.body.back()};
  EXPECT_THROW(TrialRunner(rod(), no_jaws, TrialProtocol{}), std::runtime_error);
  EXPECT_THROW(TrialRunner(VoxelSet{}, g, TrialProtocol{}), std::runtime_error);
  TrialProtocol weightless;
  weightless.mass = 0.0;
  EXPECT_THROW(TrialRunner(rod(), g, weightless), std::runtime_error);
  const TrialRunner runner(rod(), g, TrialProtocol{});
  try {
    runner.run({test::frame_centred_on({5, 5, 5}, g.depth)}, 2);
    ADD_FAILURE() << "an empty crop ran";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("no occupied voxel"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspmap::sim
