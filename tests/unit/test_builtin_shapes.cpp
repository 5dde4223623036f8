// The built-in targets: analytic counts, the satellite's gripper-scale parts,
// refusals, and (when the module is built) the reader plugin through the ABI.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspmap/io/builtin_shapes.hpp"
#include "graspmap/plugin_abi.h"
#include "plugin_test_util.hpp"

namespace {

using graspmap::VoxelSet;
namespace gio = graspmap::io;

uint64_t count_voxels(const VoxelSet& s) {
  uint64_t n = 0;
  for (const auto& b : s.boxes) n += uint64_t(b.size[0]) * b.size[1] * b.size[2];
  return n;
}

bool occupied(const VoxelSet& s, int32_t i, int32_t j, int32_t k) {
  for (const auto& b : s.boxes)
    if (b.min.j == j && b.min.k == k && i >= b.min.i && int64_t(i) < int64_t(b.min.i) + b.size[0]) return true;
  return false;
}

// Occupied voxels along one axis through (i, j, k), over [from, to].
int run_length(const VoxelSet& s, int axis, int32_t i, int32_t j, int32_t k, int32_t from, int32_t to) {
  int n = 0;
  for (int32_t v = from; v <= to; ++v)
    n += occupied(s, axis == 0 ? v : i, axis == 1 ? v : j, axis == 2 ? v : k);
  return n;
}

// Centres (v + 1/2) h inside [-half, half], counted one by one.
int64_t centres_inside(double half, double h) {
  int64_t n = 0;
  for (int64_t v = -100000; v < 100000; ++v) n += std::fabs((double(v) + 0.5) * h) <= half;
  return n;
}

TEST(BuiltinShapes, BoxCountIsAnalytic) {
  // 0.3 x 0.2 x 0.1 m at 1 cm: 30 x 20 x 10 centres; at 7 mm: 42 x 28 x 14
  // (|(v+1/2) 0.007| <= 0.15 for v = -21..20, and so on).
  EXPECT_EQ(count_voxels(gio::voxelize(gio::builtin_shape("builtin:box:0.3x0.2x0.1"), 0.01)), 6000u);
  EXPECT_EQ(count_voxels(gio::voxelize(gio::builtin_shape("builtin:box"), 0.007)), 42u * 28u * 14u);
  for (double h : {0.01, 0.007, 0.0033}) {
    VoxelSet s = gio::voxelize(gio::builtin_shape("builtin:box:0.25x0.13x0.31"), h);
    EXPECT_EQ(int64_t(count_voxels(s)),
              centres_inside(0.125, h) * centres_inside(0.065, h) * centres_inside(0.155, h)) << h;
  }
}

TEST(BuiltinShapes, RunsAreRowsInVoxelOrder) {
  VoxelSet s = gio::voxelize(gio::builtin_shape("builtin:satellite"), 0.02);
  ASSERT_FALSE(s.boxes.empty());
  EXPECT_EQ(s.leaf, 0.02);
  EXPECT_FALSE(s.info.at("shape").empty());
  for (size_t n = 0; n < s.boxes.size(); ++n) {
    const auto& b = s.boxes[n];
    ASSERT_GE(b.size[0], 1u);
    ASSERT_EQ(b.size[1], 1u);
    ASSERT_EQ(b.size[2], 1u);
    if (n == 0) continue;
    const auto& a = s.boxes[n - 1];
    // Ascending (k, j, i), and maximal: two runs of one row never touch.
    bool ordered = a.min.k < b.min.k || (a.min.k == b.min.k && a.min.j < b.min.j) ||
                   (a.min.k == b.min.k && a.min.j == b.min.j && int64_t(a.min.i) + a.size[0] < b.min.i);
    ASSERT_TRUE(ordered) << n;
  }
}

TEST(BuiltinShapes, SphereAndCylinderMatchTheirVolumes) {
  // Radii of 20-25 voxels, where the staircase error is well under 1%; the
  // leaves avoid centres on the cylinder's end faces.
  const double pi = 3.14159265358979323846, r = 0.1;
  for (double h : {0.005, 0.0047, 0.0041}) {
    double sphere = 4.0 / 3.0 * pi * r * r * r / (h * h * h);
    double n = double(count_voxels(gio::voxelize(gio::builtin_shape("builtin:sphere:0.1"), h)));
    EXPECT_NEAR(n / sphere, 1.0, 0.01) << h;
    // Along the axis the count of centre layers is exact; the disc is analytic.
    double cyl = double(centres_inside(0.15, h)) * pi * r * r / (h * h);
    n = double(count_voxels(gio::voxelize(gio::builtin_shape("builtin:cylinder:0.1:0.3"), h)));
    EXPECT_NEAR(n / cyl, 1.0, 0.01) << h;
  }
}

TEST(BuiltinShapes, DefaultsAndSeparateFormsAgree) {
  auto same = [](const char* a, const char* b) {
    VoxelSet x = gio::voxelize(gio::builtin_shape(a), 0.01), y = gio::voxelize(gio::builtin_shape(b), 0.01);
    return count_voxels(x) == count_voxels(y) && x.boxes.size() == y.boxes.size();
  };
  EXPECT_TRUE(same("builtin:box", "builtin:box:0.3x0.2x0.1"));
  EXPECT_TRUE(same("builtin:cylinder", "builtin:cylinder:0.1:0.3"));
  EXPECT_TRUE(same("builtin:sphere", "builtin:sphere:0.1"));
}

TEST(BuiltinShapes, SatelliteIsSizedDeterministicAndHasGripperScaleParts) {
  gio::Shape sat = gio::builtin_shape("builtin:satellite");
  VoxelSet a = gio::voxelize(sat, 0.01), b = gio::voxelize(sat, 0.01);
  uint64_t n = count_voxels(a);
  EXPECT_GT(n, 100000u);
  EXPECT_LT(n, 100000000u);
  ASSERT_EQ(a.boxes.size(), b.boxes.size());
  for (size_t q = 0; q < a.boxes.size(); ++q) {
    ASSERT_EQ(a.boxes[q].min, b.boxes[q].min);
    ASSERT_EQ(a.boxes[q].size[0], b.boxes[q].size[0]);
  }
  graspmap::IndexBounds box = bounds_of(a);
  double span_x = (box.hi.i - box.lo.i + 1) * 0.01, span_y = (box.hi.j - box.lo.j + 1) * 0.01;
  EXPECT_GT(std::max(span_x, span_y), 2.5);
  EXPECT_LT(std::max(span_x, span_y), 4.5);
  // Boom: 4 cm diameter along x through (y, z) = (-0.3, 0.4); at x = -1.2 m
  // (i = -120) it is 4 voxels across in y (row k = 40) and in z (column j = -30).
  EXPECT_EQ(run_length(a, 1, -120, 0, 40, -40, -20), 4);
  EXPECT_EQ(run_length(a, 2, -120, -30, 0, 30, 50), 4);
  // Solar yoke: 4 cm rod along y at (x, z) = (0, 0.1), between bus and panel.
  EXPECT_EQ(run_length(a, 0, 0, 65, 10, -10, 10), 4);
  // Grapple bar: 3 cm square rail at x in [0.58, 0.61], y in [0.18, 0.21].
  EXPECT_EQ(run_length(a, 0, 0, 19, 0, 52, 70), 3);
  // Adapter ring: 2.5 cm wall, r in [0.275, 0.30], seen along +x at z = -0.645.
  int ring = run_length(a, 0, 0, 0, -65, 20, 40);
  EXPECT_GE(ring, 2);
  EXPECT_LE(ring, 3);
  // Nozzle rim near its exit (z = -0.945, r ~ 0.178): a 2 cm wall.
  int rim = run_length(a, 0, 0, 0, -95, 10, 25);
  EXPECT_GE(rim, 2);
  EXPECT_LE(rim, 3);
  // Solar panel: 2 cm thick at y = 1.2, z = 0.1.
  EXPECT_EQ(run_length(a, 0, 0, 120, 10, -10, 10), 2);
}

TEST(BuiltinShapes, MalformedSpecsAreRefusedWithTheAcceptedForms) {
  for (const char* bad :
       {"builtin:", "builtin:cube", "satellite", "builtin:satellite:2", "builtin:box:", "builtin:box:0.3x0.2",
        "builtin:box:0.3x0.2x", "builtin:box:0.3xx0.2x0.1", "builtin:box:0.3x-0.2x0.1", "builtin:box:0x1x1",
        "builtin:box:nanx1x1", "builtin:box:1e400x1x1", "builtin:box:0.3x0.2x0.1x0.4", "builtin:sphere:",
        "builtin:sphere: 0.1", "builtin:sphere:0x1p-3", "builtin:sphere:inf", "builtin:sphere:0.1:2",
        "builtin:cylinder:0.1", "builtin:cylinder:0.1:", "builtin:cylinder:0.1:0.2:0.3", "builtin:sphere:1m"}) {
    try {
      gio::builtin_shape(bad);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const std::invalid_argument& e) {
      std::string msg = e.what();
      EXPECT_NE(msg.find("builtin:box[:AxBxC]"), std::string::npos) << msg;
      EXPECT_NE(msg.find(bad), std::string::npos) << msg;
      EXPECT_EQ(msg.find('\n'), std::string::npos) << msg;
    }
  }
}

TEST(BuiltinShapes, LeafGuardsGiveTheEstimate) {
  gio::Shape box = gio::builtin_shape("builtin:box:1x1x1");
  for (double bad : {0.0, -0.01, std::nan(""), HUGE_VAL}) EXPECT_THROW(gio::voxelize(box, bad), std::invalid_argument);
  try {
    gio::voxelize(box, 1e-4);  // 1e12 centres
    ADD_FAILURE() << "1e12 centres accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("1e+12"), std::string::npos) << e.what();
  }
  try {
    gio::voxelize(gio::builtin_shape("builtin:satellite"), 1e-10);  // ~4e10 voxels along y
    ADD_FAILURE() << "leaf 1e-10 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("limit 2e9"), std::string::npos) << e.what();
  }
}

// ---- the plugin module through the C ABI, when the build has produced it ----

struct Collector {
  double leaf = 0;
  int calls_before_resolution = 0;
  int refuse_after = -1;  // refuse the n-th add_box (0-based); -1 never
  VoxelSet set;
};

int on_resolution(void* host, double leaf) {
  static_cast<Collector*>(host)->leaf = leaf;
  return GM_OK;
}
int on_box(void* host, const int32_t min[3], const uint32_t size[3]) {
  auto* c = static_cast<Collector*>(host);
  if (c->leaf == 0) ++c->calls_before_resolution;
  if (c->refuse_after >= 0 && int(c->set.boxes.size()) == c->refuse_after) return GM_ERROR;
  graspmap::VoxelBox b;
  b.min = {min[0], min[1], min[2]};
  for (int a = 0; a < 3; ++a) b.size[a] = size[a];
  c->set.boxes.push_back(b);
  return GM_OK;
}
void on_info(void* host, const char* key, const char* value) { static_cast<Collector*>(host)->set.info[key] = value; }

// The built-in reader as the host loads it (kept loaded for the process).
const graspmap::LoadedPlugin* load_builtin_reader() {
#ifdef GRASPMAP_PLUGIN_DIR
  static graspmap::PluginRegistry reg;
  std::string path = std::string(GRASPMAP_PLUGIN_DIR) + "/gm_readers_builtin.so";
  if (!std::ifstream(path).good()) return nullptr;
  if (reg.plugins().empty() && !reg.load(path)) return nullptr;
  const graspmap::LoadedPlugin& p = reg.plugins()[0];
  if (p.abi_version != GM_ABI_VERSION || !p.reader() || std::strcmp(p.name, "builtin") != 0) return nullptr;
  return &p;
#else
  return nullptr;
#endif
}

TEST(BuiltinPlugin, ReadsThroughTheAbiAndRefusesCleanly) {
  const graspmap::LoadedPlugin* reader = load_builtin_reader();
  if (!reader) GTEST_SKIP() << "gm_readers_builtin module not built";
  EXPECT_STREQ(reader->reader()->prefixes, "builtin:");
  EXPECT_STREQ(reader->reader()->extensions, "");
  auto read = [&](const char* source, const gm_option* opt, size_t n, const gm_voxel_sink* sink, char* err,
                  size_t len) { return graspmap::test::read_with(*reader, source, opt, n, sink, err, len); };
  char err[512];
  Collector c;
  gm_voxel_sink sink{&c, on_resolution, on_box, on_info, nullptr};
  gm_option leaf{"leaf", "0.02"};
  ASSERT_EQ(read("builtin:satellite", &leaf, 1, &sink, err, sizeof err), GM_OK) << err;
  VoxelSet direct = gio::voxelize(gio::satellite(), 0.02);
  EXPECT_EQ(c.leaf, 0.02);
  EXPECT_EQ(c.calls_before_resolution, 0);
  EXPECT_EQ(c.set.boxes.size(), direct.boxes.size());
  EXPECT_EQ(count_voxels(c.set), count_voxels(direct));
  EXPECT_EQ(c.set.info["shape"], direct.info["shape"]);

  Collector d;
  sink.host = &d;
  ASSERT_EQ(read("builtin:box", nullptr, 0, &sink, err, sizeof err), GM_OK) << err;
  EXPECT_EQ(d.leaf, 0.01);  // the default leaf
  EXPECT_EQ(count_voxels(d.set), 6000u);

  gm_option unknown{"resolution", "0.01"};
  EXPECT_EQ(read("builtin:box", &unknown, 1, &sink, err, sizeof err), GM_ERROR);
  EXPECT_NE(std::string(err).find("'resolution'"), std::string::npos) << err;
  for (const char* v : {"0", "-1", "nan", "inf", "", "0.01m"}) {
    gm_option bad{"leaf", v};
    EXPECT_EQ(read("builtin:box", &bad, 1, &sink, err, sizeof err), GM_ERROR) << v;
  }
  gm_option tiny{"leaf", "1e-10"};
  EXPECT_EQ(read("builtin:satellite", &tiny, 1, &sink, err, sizeof err), GM_ERROR);
  EXPECT_NE(std::string(err).find("voxels along"), std::string::npos) << err;
  EXPECT_EQ(read("builtin:box:1x2", nullptr, 0, &sink, err, sizeof err), GM_ERROR);
  EXPECT_NE(std::string(err).find("accepted forms"), std::string::npos) << err;

  // A host that refuses a box stops the read with an error, no exception;
  // a short buffer is truncated and terminated.
  Collector e;
  e.refuse_after = 3;
  sink.host = &e;
  char small[8];
  EXPECT_EQ(read("builtin:box", nullptr, 0, &sink, small, sizeof small), GM_ERROR);
  EXPECT_EQ(std::strlen(small), sizeof small - 1);
  EXPECT_EQ(e.set.boxes.size(), 3u);
}

}  // namespace

// builtin:pyramid against its analytic solid, every centre of its bounding
// box tested one by one with the profile of docs/targets.md.
TEST(BuiltinShapes, PyramidCountMatchesTheAnalyticSolid) {
  for (double h : {0.01, 0.0047}) {
    uint64_t expected = 0;
    const int64_t lo = int64_t(std::floor(-0.1 / h)) - 1, hi = int64_t(std::floor(0.1 / h)) + 1;
    for (int64_t k = -1; k <= int64_t(0.5 / h) + 1; ++k)
      for (int64_t j = lo; j <= hi; ++j)
        for (int64_t i = lo; i <= hi; ++i) {
          const double x = (double(i) + 0.5) * h, y = (double(j) + 0.5) * h, z = (double(k) + 0.5) * h;
          const double u = 1 - z / 0.5, r = 0.01 + 0.09 * (u * u);
          expected += z >= 0 && z <= 0.5 && x * x + y * y <= r * r;
        }
    EXPECT_EQ(count_voxels(gio::voxelize(gio::builtin_shape("builtin:pyramid"), h)), expected) << h;
  }
  // Its volume: pi * integral of r(z)^2 over [0, 0.5].
  const double volume = M_PI * 0.5 * (0.01 * 0.01 + 2 * 0.01 * 0.09 / 3 + 0.09 * 0.09 / 5);
  EXPECT_NEAR(double(count_voxels(gio::voxelize(gio::builtin_shape("builtin:pyramid"), 0.005))) * 1.25e-7, volume,
              0.03 * volume);
  EXPECT_THROW(gio::builtin_shape("builtin:pyramid:0.5"), std::invalid_argument);
}
