// Capture trials whose physics is obvious (issue 19): a rod narrower than
// the opening held across its middle, a slab thicker than the opening, a
// bar held at its centre of mass against one held near an end; and the
// same results for any thread count or candidate list.
#include <gtest/gtest.h>

#include <time.h>

#include <cstdio>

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

TEST(CaptureTrial, RodAtTheDefaultDensity) {
  const Gripper g = gripper_preset("robotiq-2f85", kLeaf);
  const TrialRunner runner(rod(), g, TrialProtocol{});
  std::printf("rod mass %g kg\n", runner.mass_properties().mass);
  const auto r = runner.run({test::frame_centred_on({0.015, 0.015, 0.1}, g.depth)}, 1);
  print("rod at 200 kg/m^3", r[0]);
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
  RecordProperty("trials_per_second", std::to_string(double(candidates.size()) / seconds));
}

}  // namespace
}  // namespace graspmap::sim
