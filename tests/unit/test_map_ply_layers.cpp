// map.ply's corridor flags and filtered vertices (io/map_ply.hpp): written
// in voxel order among the scored vertices, read back by read_map_ply into
// the same structure, absent when a run had neither; the test reader
// (ply_reader.hpp) checks the bytes from the PLY description alone.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>

#include "graspmap/io/map_ply.hpp"
#include "ply_reader.hpp"
#include "run_cli.hpp"

namespace graspmap {
namespace {

constexpr double kLeaf = 0.01;

// Three scored voxels over two rolls, and the corridor's flags.
io::MapPlyData scored_map() {
  io::MapPlyData d;
  d.leaf = kLeaf;
  d.rolls = 2;
  d.voxels = {{0, 0, 0}, {3, 1, 0}, {-2, 0, 4}};
  d.normals = {{0, 0, 1}, {1, 0, 0}, {0, -1, 0}};
  d.value = {0.25, 0, 0.5};
  d.best_roll = {1, 0, 0};
  d.roll_scores = {0.125, 0.25, 0, 0, 0.5, 0.375};
  d.comments = {{"resolution", "0.01"}, {"rolls", "2"}};
  return d;
}

std::string write(const io::MapPlyData& d, const test::ScratchDir& dir, const std::string& name) {
  const std::string path = dir.str() + "/" + name;
  io::write_map_ply(path, d);
  return path;
}

TEST(MapPlyLayers, CorridorFlagsAndFilteredVerticesRoundTripInVoxelOrder) {
  test::ScratchDir dir;
  io::MapPlyData d = scored_map();
  d.corridor_failed = {0, 1, 1, 1, 0, 0};
  // One before every scored voxel, one between the second and the third
  // (k = 1 lies after k = 0 and before k = 4), one after them all.
  d.filtered_voxels = {{5, -1, -1}, {0, 0, 1}, {0, 0, 9}};
  d.filtered_normals = {{0, 0, -1}, {0, 1, 0}, {-1, 0, 0}};
  d.filtered_by = {io::kFilteredByCone, io::kFilteredByReach, io::kFilteredByCone | io::kFilteredByReach};
  const std::string path = write(d, dir, "map.ply");

  const test::Ply p = test::read_ply(path);
  ASSERT_EQ(p.count, 6u);
  const std::vector<double> z = p.columns.at("z"), filtered = p.columns.at("filtered");
  const std::vector<double> want_z = {-0.005, 0.005, 0.005, 0.015, 0.045, 0.095};
  const std::vector<double> want_filtered = {1, 0, 0, 2, 0, 3};
  for (size_t v = 0; v < 6; ++v) {
    EXPECT_NEAR(z[v], want_z[v], 1e-7) << v;
    EXPECT_EQ(filtered[v], want_filtered[v]) << v;
    EXPECT_EQ(std::isnan(p.columns.at("score")[v]), want_filtered[v] != 0) << v;
    EXPECT_EQ(std::isnan(p.columns.at("score_r1")[v]), want_filtered[v] != 0) << v;
  }
  // The scored vertices' flags, roll by roll; a filtered vertex's are
  // kNotEvaluated (255).
  EXPECT_EQ(p.columns.at("corridor_r0"), (std::vector<double>{255, 0, 1, 255, 0, 255}));
  EXPECT_EQ(p.columns.at("corridor_r1"), (std::vector<double>{255, 1, 1, 255, 0, 255}));
  EXPECT_EQ(p.columns.at("red")[0], double(io::kFragileGrey));

  const io::MapPlyData back = io::read_map_ply(path);
  EXPECT_EQ(back.voxels, d.voxels);
  EXPECT_EQ(back.value, d.value);
  EXPECT_EQ(back.roll_scores, d.roll_scores);
  EXPECT_EQ(back.corridor_failed, d.corridor_failed);
  EXPECT_EQ(back.filtered_voxels, d.filtered_voxels);
  EXPECT_EQ(back.filtered_by, d.filtered_by);
  ASSERT_EQ(back.filtered_normals.size(), 3u);
  EXPECT_EQ(back.filtered_normals[2].x, -1.0);
  EXPECT_TRUE(back.has_filters);
  EXPECT_EQ(io::encode_map_ply(back), io::encode_map_ply(d));
}

TEST(MapPlyLayers, AMapWithNeitherWritesNeitherProperty) {
  test::ScratchDir dir;
  const std::string path = write(scored_map(), dir, "map.ply");
  const test::Ply p = test::read_ply(path);
  EXPECT_EQ(p.count, 3u);
  EXPECT_EQ(p.columns.count("corridor_r0"), 0u);
  EXPECT_EQ(p.columns.count("filtered"), 0u);
  const io::MapPlyData back = io::read_map_ply(path);
  EXPECT_TRUE(back.corridor_failed.empty());
  EXPECT_TRUE(back.filtered_voxels.empty());
  EXPECT_FALSE(back.has_filters);
  // A filter that removed nothing still writes the property, all 0.
  io::MapPlyData none = scored_map();
  none.has_filters = true;
  EXPECT_EQ(test::read_ply(write(none, dir, "none.ply")).columns.at("filtered"), (std::vector<double>{0, 0, 0}));
}

TEST(MapPlyLayers, ReadRefusesABestRollOrFilterValueOutOfRangeInOneLine) {
  test::ScratchDir dir;
  io::MapPlyData d = scored_map();
  d.best_roll[2] = 2;
  const std::string roll = write(d, dir, "roll.ply");
  try {
    io::read_map_ply(roll);
    ADD_FAILURE() << "a best_roll of 2 in a map of 2 rolls was read";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "'" + roll + "' is not a graspmap map.ply: vertex 2 has best_roll 2 of 2 rolls; "
                                      "give the map.ply of a plan");
  }
  d = scored_map();
  d.filtered_voxels = {{9, 9, 9}};
  d.filtered_normals = {{0, 0, 1}};
  d.filtered_by = {4};
  const std::string bits = write(d, dir, "bits.ply");
  try {
    io::read_map_ply(bits);
    ADD_FAILURE() << "a filtered value of 4 was read";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("vertex 3 has filtered 4"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace graspmap
