// Probes of one candidate: counts derived by hand, the spec's tie rules, and
// the fast row-span path against the plain reference path on random poses.
#include <gtest/gtest.h>

#include <random>

#include "graspmap/pose.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/surface_hash.hpp"
#include "backends/reference/octree_oracle.hpp"
#include "backends/reference/reference_probe.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

Gripper small_simple(double h) {
  Gripper g{"small", "test", 0.05, 0.02, 0.01, {}};
  g.body.push_back({{0.025, 0, -0.005}, {0.025 + h, 0.02, 0.005}});
  g.body.push_back({{-0.025 - h, 0, -0.005}, {-0.025, 0.02, 0.005}});
  g.body.push_back({{-0.025 - h, -h, -0.005}, {0.025 + h, 0, 0.005}});
  return g;
}

// Approach straight down onto the voxel (30, 30, 9): x = +x, y = -z, z = +y.
Frame down_at(double h) {
  Frame f = candidate_frame(voxel_centre(Index3{30, 30, 9}, h), {0, 0, -1}, 0, 0, 4);
  return f;
}

struct Probe {
  gm_probes p;
  std::vector<gm_ray> rays;
};

Probe fast(const OccupancyGrid& g, const Surface& s, const ProbeSetup& st, const Frame& f) {
  Probe r;
  r.rays.resize(st.rays() + 1);
  probe_fast(g, s, st, f, r.p, r.rays.data());
  return r;
}

}  // namespace

TEST(Probes, FrameOfADownwardNormal) {
  Frame f = down_at(0.01);
  EXPECT_EQ(f.x.x, 1.0);
  EXPECT_EQ(f.y.z, -1.0);
  EXPECT_EQ(f.z.y, 1.0);
}

TEST(Probes, HandDerivedCountsOnASlab) {
  const double h = 0.01;
  OccupancyGrid g = build_grid(test::voxel_block(h, {0, 0, 0}, {59, 59, 9}), 8);
  Surface s = extract_surface(g);
  s.normals.assign(s.voxels.size(), Vec3{0, 0, -1});
  ProbeSetup st = make_probe_setup(small_simple(h), h, GM_NEEDS_REGION | GM_NEEDS_BODY | GM_NEEDS_RAYS | GM_NEEDS_NORMALS);
  ASSERT_EQ(st.ny, 2u);
  ASSERT_EQ(st.nz, 1u);
  Probe r = fast(g, s, st, down_at(h));
  // Region: x offsets -2..2, depths 0..2, one layer in z: 15 centres, all occupied.
  EXPECT_EQ(r.p.region_total, 15u);
  EXPECT_EQ(r.p.region_occupied, 15u);
  // Body: the jaws at x offsets +-3, depths 0..2; the palm row above is empty.
  EXPECT_EQ(r.p.collisions, 6u);
  // Rays start on lattice faces (x = 0.28 and 0.33, z = 0.09 and 0.08): on a
  // face means in the upper cell, which is occupied: every ray hits at 0.
  EXPECT_EQ(r.p.rays, 4u);
  EXPECT_EQ(r.p.hits, 4u);
  EXPECT_EQ(r.p.hits_left, 2u);
  EXPECT_EQ(r.p.hits_right, 2u);
  for (uint32_t i = 0; i < 4; ++i) EXPECT_EQ(r.rays[i].depth, 0.0);
  // The first pair runs in the top layer (surface), the second one below it (interior).
  EXPECT_EQ(r.p.hits_with_normal, 2u);
  EXPECT_TRUE(r.rays[0].has_normal && r.rays[1].has_normal);
  EXPECT_FALSE(r.rays[2].has_normal || r.rays[3].has_normal);
}

TEST(Probes, HandDerivedRaysOnAThinFin) {
  const double h = 0.01;
  OccupancyGrid g = build_grid(test::voxel_block(h, {30, 0, 0}, {30, 59, 9}), 8);
  Surface s = extract_surface(g);
  s.normals.assign(s.voxels.size(), Vec3{1, 0, 0});
  ProbeSetup st = make_probe_setup(small_simple(h), h, GM_NEEDS_REGION | GM_NEEDS_BODY | GM_NEEDS_RAYS | GM_NEEDS_NORMALS);
  Probe r = fast(g, s, st, down_at(h));
  EXPECT_EQ(r.p.region_total, 15u);
  EXPECT_EQ(r.p.region_occupied, 3u);
  EXPECT_EQ(r.p.collisions, 0u);
  EXPECT_EQ(r.p.hits, 4u);
  EXPECT_EQ(r.p.hits_with_normal, 4u);
  // Both jaws reach the fin 2 cm in: the left ray at x = 0.30, the right one
  // just past x = 0.31 (the first point of cell 30 coming from above).
  for (uint32_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(r.rays[i].depth, 0.02, 1e-12) << i;
    EXPECT_NEAR(r.rays[i].angle_deg, 0.0, 1e-9) << i;  // normal along the closing axis
  }
}

TEST(RayWalk, CornerCrossingWithMixedDirectionsVisitsTheCornerCell) {
  // From (0.5, 1.5) to (2.5, -0.5) in units of h: at (1.5,0.5)+... the segment
  // passes through the lattice point (1, 1)*h rising in x and falling in y,
  // so the cell (1, 1) holds exactly that point and is visited.
  const double h = 1.0;
  std::vector<Index3> seen;
  auto rec = [&](int32_t i, int32_t j, int32_t k) {
    seen.push_back({i, j, k});
    return false;
  };
  walk_segment(Vec3{0.5, 1.5, 0.5}, Vec3{1.5, 0.5, 0.5}, h, rec);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen[0], (Index3{0, 1, 0}));
  EXPECT_EQ(seen[1], (Index3{1, 1, 0}));
  EXPECT_EQ(seen[2], (Index3{1, 0, 0}));
  // Rising on both axes through the lattice point: the diagonal cells are
  // never entered.
  seen.clear();
  walk_segment(Vec3{0.5, 0.5, 0.5}, Vec3{1.5, 1.5, 0.5}, h, rec);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[1], (Index3{1, 1, 0}));
}

TEST(RayWalk, EndPointOnAFace) {
  std::vector<Index3> seen;
  auto rec = [&](int32_t i, int32_t j, int32_t k) {
    seen.push_back({i, j, k});
    return false;
  };
  // Rising and ending exactly on the face x = 2: cell 2 holds the end point.
  walk_segment(Vec3{0.5, 0.5, 0.5}, Vec3{2.0, 0.5, 0.5}, 1.0, rec);
  ASSERT_EQ(seen.size(), 3u);
  EXPECT_EQ(seen.back().i, 2);
  // Falling and ending on the face x = 1: the end point is in cell 1, cell 0
  // is never reached.
  seen.clear();
  walk_segment(Vec3{2.5, 0.5, 0.5}, Vec3{1.0, 0.5, 0.5}, 1.0, rec);
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen.back().i, 1);
}

// Fast path against the reference path on random poses over a random blob,
// including poses whose box faces land on voxel centres (h = W/8), with and
// without the brick index (which lets body boxes in free space be skipped),
// and with the blob `shift` voxels away from the origin along every axis (the
// fast path's no-test shortcut bounds rounding by the coordinates' size).
static void compare_paths(const Gripper& gr, double h, uint32_t seed, int poses, int32_t shift = 0) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const double sh = shift * h;
  VoxelSet set = test::voxels_where(h, {shift - 12, shift - 12, shift - 12}, {shift + 12, shift + 12, shift + 12}, [&](const Vec3& q) {
    const Vec3 p{q.x - sh, q.y - sh, q.z - sh};
    double r = 9 * h * (1 + 0.3 * std::sin(p.x / h) * std::cos(p.y / (2 * h)));
    return p.x * p.x + p.y * p.y + 1.5 * p.z * p.z < r * r || std::fabs(p.y - 2 * h) < 0.6 * h;
  });
  OccupancyGrid g = build_grid(set, int32_t(std::ceil(gr.reach() / h)) + 2);
  Surface s = extract_surface(g);
  s.normals.assign(s.voxels.size(), Vec3{0, 0, 1});
  for (size_t v = 0; v < s.voxels.size(); ++v) s.normals[v] = normalized(Vec3{u(rng), u(rng), u(rng)});
  auto tree = octree_of(g);
  const BrickIndex bricks(g);
  const SurfaceHash hash(s);
  FastProbeOptions hashed(&bricks);
  hashed.surface_hash = &hash;
  ProbeSetup st = make_probe_setup(gr, h, GM_NEEDS_REGION | GM_NEEDS_BODY | GM_NEEDS_RAYS | GM_NEEDS_NORMALS);
  std::vector<gm_ray> rf(st.rays()), rr(st.rays()), rb(st.rays()), rh(st.rays());
  for (int t = 0; t < poses; ++t) {
    const Index3 c = s.voxels[rng() % s.voxels.size()];
    Vec3 n;
    if (t % 3 == 0) {  // axis-aligned: box faces on lattice planes and centres
      int a = int(rng() % 3);
      double sg = (rng() & 1) ? 1 : -1;
      n = {a == 0 ? sg : 0, a == 1 ? sg : 0, a == 2 ? sg : 0};
    } else {
      n = normalized(Vec3{u(rng), u(rng), u(rng)});
    }
    Frame f = candidate_frame(voxel_centre(c, h), n, (t % 5 == 0) ? 0.3 * h * u(rng) : 0.0, uint32_t(rng() % 4), 4);
    gm_probes pf, pr, pb, ph;
    probe_fast(g, s, st, f, pf, rf.data());
    probe_reference(g, s, st, f, OctreeOracle{tree.get()}, pr, rr.data());
    probe_fast(g, s, st, f, pb, rb.data(), FastProbeOptions(&bricks));
    probe_fast(g, s, st, f, ph, rh.data(), hashed);
    ASSERT_EQ(terms_of(pf), terms_of(pr)) << "pose " << t;
    ASSERT_EQ(terms_of(pb), terms_of(pr)) << "pose " << t << " (brick index)";
    ASSERT_EQ(terms_of(ph), terms_of(pr)) << "pose " << t << " (surface hash)";
    ASSERT_EQ(pf.region_total, pr.region_total);
    ASSERT_EQ(pf.collisions, pr.collisions) << "pose " << t;
    for (uint32_t r = 0; r < st.rays(); ++r) {
      ASSERT_EQ(rf[r].hit, rr[r].hit);
      ASSERT_EQ(rf[r].depth, rr[r].depth);
      ASSERT_EQ(rf[r].angle_deg, rr[r].angle_deg);
      ASSERT_EQ(rh[r].has_normal, rr[r].has_normal) << "pose " << t << " ray " << r;
      ASSERT_EQ(rh[r].surface_index, rr[r].surface_index) << "pose " << t << " ray " << r;
      ASSERT_EQ(rh[r].depth, rr[r].depth);
      ASSERT_EQ(rh[r].angle_deg, rr[r].angle_deg);
    }
  }
}

TEST(Probes, FastMatchesReferenceRobotiq) {
  compare_paths(gripper_preset("robotiq-2f85", 0.0835 / 8), 0.0835 / 8, 1, 400);
}

TEST(Probes, FastMatchesReferenceSimpleFine) {
  compare_paths(gripper_preset("simple", 0.0835 / 16), 0.0835 / 16, 2, 150);
}

TEST(Probes, FastMatchesReferenceYumi) { compare_paths(gripper_preset("yumi", 0.005), 0.005, 3, 300); }

TEST(Probes, FastMatchesReferenceFarFromTheOrigin) {
  // About 300 m out at h = W/8: larger coordinates, larger rounding.
  compare_paths(gripper_preset("robotiq-2f85", 0.0835 / 8), 0.0835 / 8, 4, 300, 30000);
  compare_paths(gripper_preset("simple", 0.0835 / 8), 0.0835 / 8, 5, 300, -20000);
}

TEST(Probes, FastMatchesReferenceOnAxisAlignedRolls) {
  // Rolls that are multiples of 45 degrees about axis-aligned normals put box
  // faces exactly on lattice planes and centres; the shortcut must fall back.
  const double h = 0.0835 / 8;
  Gripper gr = gripper_preset("robotiq-2f85", h);
  VoxelSet set = test::voxel_block(h, {-10, -10, -10}, {10, 10, 10});
  OccupancyGrid g = build_grid(set, int32_t(std::ceil(gr.reach() / h)) + 2);
  Surface s = extract_surface(g);
  s.normals.assign(s.voxels.size(), Vec3{0, 0, 1});
  auto tree = octree_of(g);
  const BrickIndex bricks(g);
  ProbeSetup st = make_probe_setup(gr, h, GM_NEEDS_REGION | GM_NEEDS_BODY | GM_NEEDS_RAYS);
  std::vector<gm_ray> rf(st.rays()), rr(st.rays());
  const Vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  int n = 0;
  for (size_t v = 0; v < s.voxels.size(); v += 7)
    for (const Vec3& nn : normals)
      for (uint32_t k = 0; k < 4; ++k) {
        Frame f = candidate_frame(voxel_centre(s.voxels[v], h), nn, (n % 3) * 0.5 * h, k, 4);
        gm_probes pf, pr;
        probe_fast(g, s, st, f, pf, rf.data(), FastProbeOptions(&bricks));
        probe_reference(g, s, st, f, OctreeOracle{tree.get()}, pr, rr.data());
        ASSERT_EQ(terms_of(pf), terms_of(pr)) << "voxel " << v << " roll " << k;
        ++n;
      }
  EXPECT_GT(n, 1000);
}

// The base of robotiq-2f85 is proven free once per voxel for all its rolls
// (roll_free_body, a box around the base at every roll). On a blob with
// random and axis-aligned normals, both outcomes occur, a "free" proof holds
// at every roll for the base alone, and the terms with the proof are the
// reference path's.
TEST(Probes, RollEnvelopeProofKeepsEveryTerm) {
  const double h = 0.0835 / 8;
  const Gripper gr = gripper_preset("robotiq-2f85", h);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  VoxelSet set = test::voxels_where(h, {-14, -14, -14}, {14, 14, 14}, [&](const Vec3& q) {
    double r = 8 * h * (1 + 0.4 * std::sin(q.x / h) * std::cos(q.z / (2 * h)));
    return q.x * q.x + 1.3 * q.y * q.y + q.z * q.z < r * r || std::fabs(q.z + 3 * h) < 0.6 * h;
  });
  OccupancyGrid g = build_grid(set, int32_t(std::ceil(gr.reach() / h)) + 2);
  Surface s = extract_surface(g);
  auto tree = octree_of(g);
  const BrickIndex bricks(g);
  ProbeSetup st = make_probe_setup(gr, h, GM_NEEDS_REGION | GM_NEEDS_BODY);
  ASSERT_EQ(st.envelopes.size(), 1u);  // the base only: pads and links sit far from the roll axis
  const uint32_t base = st.envelopes[0].body;
  EXPECT_EQ(base, 4u);
  int proven = 0, not_proven = 0;
  const uint32_t R = 4;
  for (int t = 0; t < 300; ++t) {
    const Index3 c = s.voxels[rng() % s.voxels.size()];
    Vec3 n = normalized(Vec3{u(rng), u(rng), u(rng)});
    if (t % 4 == 0) n = Vec3{0, 0, (t % 8 == 0) ? 1.0 : -1.0};
    const double standoff = (t % 5 == 0) ? 0.4 * h : 0.0;
    const Vec3 centre = voxel_centre(c, h);
    const uint64_t free_body = roll_free_body(g, st, candidate_frame(centre, n, standoff, 0, R), &bricks);
    ASSERT_EQ(free_body & ~(uint64_t(1) << base), 0u);
    (free_body ? proven : not_proven) += 1;
    for (uint32_t k = 0; k < R; ++k) {
      const Frame f = candidate_frame(centre, n, standoff, k, R);
      if (free_body) {
        EXPECT_FALSE(box_has_occupied(g.view(), st.boxes.body[base], h, st.eps, f, nullptr));
      }
      gm_probes pf, pr;
      FastProbeOptions o(&bricks);
      o.free_body = free_body;
      probe_fast(g, s, st, f, pf, nullptr, o);
      probe_reference(g, s, st, f, OctreeOracle{tree.get()}, pr, nullptr);
      ASSERT_EQ(terms_of(pf), terms_of(pr)) << "pose " << t << " roll " << k;
    }
  }
  EXPECT_GT(proven, 30);
  EXPECT_GT(not_proven, 30);
}

TEST(Probes, BrickIndexIsExactAboutEmptiness) {
  const double h = 0.01;
  OccupancyGrid g = build_grid(test::voxel_block(h, {3, 5, 7}, {3, 5, 7}), 20);
  const BrickIndex b(g);
  EXPECT_TRUE(b.any(3, 3, 5, 5, 7, 7));
  EXPECT_TRUE(b.any(-100, 100, -100, 100, -100, 100));
  // Boxes that miss the voxel's brick entirely are empty; a brick's flag covers all of it.
  EXPECT_FALSE(b.any(-30, -10, -30, 30, -30, 30));
  EXPECT_FALSE(b.any(3, 3, 5, 5, 30, 40));
}

TEST(Probes, SuperimpositionAloneComputesNoRays) {
  const double h = 0.01;
  OccupancyGrid g = build_grid(test::voxel_block(h, {0, 0, 0}, {59, 59, 9}), 8);
  Surface s = extract_surface(g);
  s.normals.assign(s.voxels.size(), Vec3{0, 0, -1});
  ProbeSetup st = make_probe_setup(small_simple(h), h, GM_NEEDS_REGION | GM_NEEDS_BODY);
  EXPECT_EQ(st.rays(), 0u);
  Probe r = fast(g, s, st, down_at(h));
  EXPECT_EQ(r.p.rays, 0u);
  EXPECT_EQ(r.p.hits, 0u);
  EXPECT_EQ(r.p.region_total, 15u);
}

TEST(Pose, FramesAreRightHandedAndQuaternionsMatch) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int t = 0; t < 200; ++t) {
    Vec3 n = t < 6 ? Vec3{t == 0 ? 1.0 : t == 1 ? -1.0 : 0, t == 2 ? 1.0 : t == 3 ? -1.0 : 0, t == 4 ? 1.0 : t == 5 ? -1.0 : 0}
                   : normalized(Vec3{u(rng), u(rng), u(rng)});
    Frame f = candidate_frame({0.1, 0.2, 0.3}, n, 0.01, uint32_t(t % 4), 4);
    EXPECT_NEAR(dot(f.x, f.y), 0, 1e-12);
    EXPECT_NEAR(dot(f.x, f.z), 0, 1e-12);
    EXPECT_NEAR(norm(f.x), 1, 1e-12);
    EXPECT_NEAR(norm(f.z), 1, 1e-12);
    Vec3 zz = cross(f.x, f.y);
    EXPECT_NEAR(norm(zz - f.z), 0, 1e-15);
    EXPECT_NEAR(norm(f.o - (Vec3{0.1, 0.2, 0.3} - 0.01 * n)), 0, 1e-15);  // standoff backs away
    auto q = frame_quaternion(f);
    EXPECT_GE(q[0], 0);
    // Rotating the world axes by q gives the frame's axes.
    auto rot = [&](Vec3 v) {
      Vec3 qv{q[1], q[2], q[3]};
      Vec3 t2 = 2.0 * cross(qv, v);
      return v + q[0] * t2 + cross(qv, t2);
    };
    EXPECT_NEAR(norm(rot({1, 0, 0}) - f.x), 0, 1e-12);
    EXPECT_NEAR(norm(rot({0, 1, 0}) - f.y), 0, 1e-12);
    EXPECT_NEAR(norm(rot({0, 0, 1}) - f.z), 0, 1e-12);
  }
  // Roll k turns the closing direction by k*180/R degrees about the approach.
  Frame a = candidate_frame({0, 0, 0}, {0, 0, 1}, 0, 0, 4), b = candidate_frame({0, 0, 0}, {0, 0, 1}, 0, 1, 4);
  EXPECT_NEAR(std::acos(dot(a.x, b.x)) * 180 / M_PI, 45.0, 1e-9);
  EXPECT_EQ(roll_degrees(3, 4), 135.0);
}
