// The sparse layout (sparse_grid.hpp) against the dense grid on random voxel
// sets: occupied(), span counts (across bricks, outside the grid, negative
// indices), the surface, the normals and the probe terms; and the layout
// choice against a memory budget (grid_layout.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <type_traits>

#include "graspmap/grid_layout.hpp"
#include "graspmap/core/gripper.hpp"
#include "graspmap/normals.hpp"
#include "backends/reference/octree_oracle.hpp"
#include "backends/reference/reference_probe.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/probes.hpp"
#include "graspmap/surface.hpp"
#include "test_grids.hpp"

using namespace graspmap;

namespace {

// Both layouts of one set, with the same margin.
struct Pair {
  OccupancyGrid dense;
  SparseGrid sparse;
};

Pair both_layouts(const VoxelSet& set, int32_t margin, GridLayout* chosen_sparse = nullptr) {
  LayoutPlan d = plan_layout(set, margin, GridLayout::Dense, 0);
  LayoutPlan s = plan_layout(set, margin, GridLayout::Sparse, 0);
  Pair p;
  Grid gd = build_layout(set, d), gs = build_layout(set, s);
  if (chosen_sparse) *chosen_sparse = gs.layout();
  gd.visit([&](const auto& g) {
    if constexpr (std::is_same_v<std::decay_t<decltype(g)>, OccupancyGrid>) p.dense = g;
  });
  gs.visit([&](const auto& g) {
    if constexpr (std::is_same_v<std::decay_t<decltype(g)>, SparseGrid>) p.sparse = g;
  });
  return p;
}

}  // namespace

TEST(SparseGrid, OccupiedAndSpansMatchDense) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    VoxelSet set = test::random_boxes(seed, 60);
    GridLayout l = GridLayout::Dense;
    Pair p = both_layouts(set, 5, &l);
    ASSERT_EQ(l, GridLayout::Sparse);
    const GridShape& sh = p.dense.shape();
    ASSERT_EQ(p.sparse.shape().nx, sh.nx);
    EXPECT_EQ(p.sparse.count_all(), p.dense.count_all());
    EXPECT_LT(p.sparse.stored_bricks(), SparseGrid::brick_count(sh));  // some bricks stay empty
    for (int32_t k = sh.min.k - 2; k < sh.min.k + sh.nz + 2; ++k)
      for (int32_t j = sh.min.j - 2; j < sh.min.j + sh.ny + 2; ++j) {
        for (int32_t i = sh.min.i - 3; i < sh.min.i + sh.nx + 3; ++i)
          ASSERT_EQ(p.sparse.occupied(i, j, k), p.dense.occupied(i, j, k)) << i << " " << j << " " << k;
        std::mt19937 rng(uint32_t(seed * 1000 + j * 31 + k));
        for (int t = 0; t < 40; ++t) {
          int32_t a = sh.min.i - 80 + int32_t(rng() % uint32_t(sh.nx + 160));
          int32_t b = a + int32_t(rng() % 200);  // up to 4 words: several bricks
          ASSERT_EQ(p.sparse.count_span(a, b, j, k), p.dense.count_span(a, b, j, k)) << a << ".." << b;
        }
      }
    GridAccessor ad(p.dense);
    GridAccessor as(p.sparse);
    std::mt19937 rng(seed);
    for (int t = 0; t < 20000; ++t) {
      int32_t i = sh.min.i - 4 + int32_t(rng() % uint32_t(sh.nx + 8)), j = sh.min.j - 4 + int32_t(rng() % uint32_t(sh.ny + 8)),
              k = sh.min.k - 4 + int32_t(rng() % uint32_t(sh.nz + 8));
      ASSERT_EQ(as.occupied(i, j, k), ad.occupied(i, j, k));
    }
  }
}

TEST(SparseGrid, SetSpanAddsBricksAndClips) {
  GridShape s;
  s.min = {-100, -9, -9};
  s.nx = 200;
  s.ny = 20;
  s.nz = 17;
  SparseGrid g(0.01, s, std::vector<bool>(SparseGrid::brick_count(s), false));
  EXPECT_EQ(g.stored_bricks(), 0u);
  EXPECT_EQ(g.count_span(-1000, 1000, 0, 0), 0u);
  g.set_span(-120, 10, -9, 7);  // clipped at the start, two words: two bricks
  g.set_span(99, 400, 10, -9);  // clipped at the end, the last word
  g.set_span(0, 5, 50, 0);      // a row outside: ignored
  EXPECT_EQ(g.stored_bricks(), 2u + 1u);
  EXPECT_EQ(g.count_all(), uint64_t(111 + 1));
  EXPECT_EQ(g.count_span(-100, -37, -9, 7), 64u);  // exactly brick 0's word
  EXPECT_EQ(g.count_span(-36, 27, -9, 7), 47u);
  EXPECT_TRUE(g.occupied(99, 10, -9));
  EXPECT_FALSE(g.occupied(100, 10, -9));
  EXPECT_EQ(SparseGrid::bytes_for(s, 3), SparseGrid::brick_count(s) * 4u + 4u * 512u);
  EXPECT_EQ(g.bytes(), SparseGrid::bytes_for(s, 3));
}

TEST(SparseGrid, SurfaceNormalsAndProbesMatchDense) {
  // A plate with a rod (normals, rays) and random boxes (brick crossings).
  const double h = 0.005;
  VoxelSet set = test::voxels_where(h, {-40, -30, -6}, {40, 30, 30}, [](const Vec3& c) {
    bool plate = c.z < 0 && std::abs(c.x) < 0.17 && std::abs(c.y) < 0.12;
    bool rod = c.z >= 0 && c.x * c.x + c.y * c.y < 0.0004;
    return plate || rod;
  });
  VoxelSet extra = test::random_boxes(9, 12);
  extra.leaf = h;
  set.merge_voxels(extra);
  Gripper gr = gripper_preset("simple", h);
  const int32_t margin = int32_t(std::ceil(gr.reach() / h)) + 2;
  Pair p = both_layouts(set, margin);
  Surface sd = extract_surface(p.dense), ss = extract_surface(p.sparse);
  ASSERT_EQ(sd.keys, ss.keys);
  NormalParams np;
  estimate_normals(p.dense, sd, np);
  estimate_normals(p.sparse, ss, np);
  for (size_t v = 0; v < sd.normals.size(); ++v) {
    ASSERT_EQ(sd.normals[v].x, ss.normals[v].x);
    ASSERT_EQ(sd.normals[v].y, ss.normals[v].y);
    ASSERT_EQ(sd.normals[v].z, ss.normals[v].z);
  }
  ProbeSetup setup = make_probe_setup(gr, h, GM_NEEDS_REGION | GM_NEEDS_BODY | GM_NEEDS_RAYS | GM_NEEDS_NORMALS);
  BrickIndex bd(p.dense), bs(p.sparse);
  EXPECT_LT(bs.bytes(), bd.bytes());
  std::vector<gm_ray> rd(setup.rays()), rs(setup.rays());
  for (size_t v = 0; v < sd.voxels.size(); v += 7)
    for (uint32_t k = 0; k < 4; ++k) {
      Frame f = candidate_frame(voxel_centre(sd.voxels[v], h), sd.normals[v], 0, k, 4);
      gm_probes a, b, c;
      probe_fast(p.dense, sd, setup, f, a, rd.data(), FastProbeOptions(&bd));
      probe_fast(p.sparse, ss, setup, f, b, rs.data(), FastProbeOptions(&bs));
      probe_fast(p.sparse, ss, setup, f, c, rs.data());
      ASSERT_TRUE(terms_of(a) == terms_of(b)) << v << " " << k;
      ASSERT_TRUE(terms_of(a) == terms_of(c)) << v << " " << k;
    }
  // The reference path's octree, built from the sparse grid, agrees too.
  auto tree = octree_of(p.sparse);
  const OctreeOracle oracle{tree.get()};
  EXPECT_EQ(tree->size(), octree_of(p.dense)->size());
  for (size_t v = 0; v < sd.voxels.size(); v += sd.voxels.size() / 12) {
    Frame f = candidate_frame(voxel_centre(sd.voxels[v], h), sd.normals[v], 0, 1, 4);
    gm_probes a, r;
    probe_fast(p.dense, sd, setup, f, a, rd.data(), FastProbeOptions(&bd));
    probe_reference(p.sparse, ss, setup, f, oracle, r, rs.data());
    ASSERT_TRUE(terms_of(a) == terms_of(r)) << v;
  }
}

TEST(GridLayout, AutoPicksSparseWhenDenseDoesNotFit) {
  // A long empty box: two small blocks 2000 voxels apart.
  VoxelSet set = test::voxel_block(0.01, {0, 0, 0}, {9, 9, 9});
  set.merge_voxels(test::voxel_block(0.01, {2000, 300, 200}, {2009, 309, 209}));
  LayoutPlan any = plan_layout(set, 4, GridLayout::Auto, 0);
  EXPECT_EQ(any.chosen, GridLayout::Dense);  // unknown budget: everything fits
  EXPECT_TRUE(any.bricks_counted);
  EXPECT_GT(any.dense_need, 20 * any.sparse_need);
  const uint64_t between = (any.dense_need + any.sparse_need) / 2;
  LayoutPlan p = plan_layout(set, 4, GridLayout::Auto, between);
  EXPECT_EQ(p.chosen, GridLayout::Sparse);
  EXPECT_EQ(p.brick_flags.size(), SparseGrid::brick_count(p.shape));
  EXPECT_EQ(plan_layout(set, 4, GridLayout::Auto, any.dense_need).chosen, GridLayout::Dense);
  EXPECT_THROW(plan_layout(set, 4, GridLayout::Dense, between), std::runtime_error);
  try {
    plan_layout(set, 4, GridLayout::Auto, any.sparse_need - 1);
    FAIL() << "a budget neither layout fits was accepted";
  } catch (const LayoutDoesNotFit& e) {
    const std::string m = e.what();
    EXPECT_EQ(e.requested(), GridLayout::Auto);
    EXPECT_NE(m.find(format_bytes(any.dense_need) + " dense"), std::string::npos) << m;
    EXPECT_NE(m.find(format_bytes(any.sparse_need) + " sparse"), std::string::npos) << m;
    EXPECT_EQ(m.find("--"), std::string::npos) << m;  // flags are the command's to name
  }
  Grid g = build_layout(set, p);
  EXPECT_EQ(g.layout(), GridLayout::Sparse);
  EXPECT_EQ(g.count_all(), 2000u);
  EXPECT_EQ(g.bytes(), p.sparse_grid);
}

TEST(GridLayout, ParsesBytesAndLayouts) {
  EXPECT_EQ(parse_bytes("512M"), uint64_t(512) << 20);
  EXPECT_EQ(parse_bytes("4G"), uint64_t(4) << 30);
  EXPECT_EQ(parse_bytes("1.5GiB"), uint64_t(3) << 29);
  EXPECT_EQ(parse_bytes("100000"), 100000u);
  EXPECT_EQ(parse_bytes("2k"), 2048u);
  EXPECT_EQ(parse_bytes("3B"), 3u);
  for (const char* bad : {"", "G", "-1G", "4X", "4GG", "0", "1e30", "0x10", "1.2.3M", "4 G", "inf", "4iB"})
    EXPECT_THROW(parse_bytes(bad), std::invalid_argument) << bad;
  EXPECT_EQ(layout_from_name("sparse"), GridLayout::Sparse);
  EXPECT_FALSE(layout_from_name("octree"));
}
