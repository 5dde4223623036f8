// map.ply's writer: a map several of its pieces long, with every optional
// property, is the header and the vertices outputs.md lays out, byte for
// byte (built here field by field), whether it is written whole or through
// write_map_ply's pieces, and it reads back.
#include <gtest/gtest.h>

#include <array>
#include <cstring>

#include "graspmap/io/colormap.hpp"
#include "graspmap/io/map_ply.hpp"

using namespace graspmap;

namespace {

io::MapPlyData sample_map(size_t n, uint32_t rolls) {
  io::MapPlyData d;
  d.leaf = 0.004;
  d.rolls = rolls;
  d.comments = {{"metric", "superimposition"}, {"source", "a\nb"}};
  d.label_names = {"hull", "panel"};
  for (size_t v = 0; v < n; ++v) {
    d.voxels.push_back({int32_t(v % 97) - 40, int32_t(v / 97), -int32_t(v % 13)});
    d.normals.push_back({0.6, -0.8 * double(v % 2), double(v) * 1e-5});
    d.value.push_back(double(v % 101) / 100);
    d.best_roll.push_back(uint8_t(v % rolls));
    for (uint32_t k = 0; k < rolls; ++k) d.roll_scores.push_back(double((v * 7 + k) % 11) / 10);
    d.label.push_back(v % 3 == 2 ? 0xffffffffu : uint32_t(v % 3));
    d.fragile.push_back(uint8_t(v % 5 == 0));
    d.p_success.push_back(double(v % 17) / 16);
    d.best_depth.push_back(-0.002 * double(v % 4));
  }
  return d;
}

template <class T>
void append(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  s.append(b, sizeof(T));
}

std::string expected_bytes(const io::MapPlyData& d) {
  std::string s = "ply\nformat binary_little_endian 1.0\ncomment graspmap metric=superimposition\n"
                  "comment graspmap source=a b\ncomment graspmap material_0=hull\ncomment graspmap material_1=panel\n"
                  "element vertex " + std::to_string(d.voxels.size()) + "\n"
                  "property float x\nproperty float y\nproperty float z\n"
                  "property double nx\nproperty double ny\nproperty double nz\n"
                  "property double score\nproperty uchar best_roll\n";
  for (uint32_t k = 0; k < d.rolls; ++k) s += "property double score_r" + std::to_string(k) + "\n";
  s += "property uchar red\nproperty uchar green\nproperty uchar blue\nproperty ushort material\n"
       "property uchar fragile\nproperty double p_success\nproperty double best_depth\nend_header\n";
  for (size_t v = 0; v < d.voxels.size(); ++v) {
    append(s, float((d.voxels[v].i + 0.5) * d.leaf));
    append(s, float((d.voxels[v].j + 0.5) * d.leaf));
    append(s, float((d.voxels[v].k + 0.5) * d.leaf));
    append(s, d.normals[v].x), append(s, d.normals[v].y), append(s, d.normals[v].z);
    append(s, d.value[v]);
    append(s, d.best_roll[v]);
    for (uint32_t k = 0; k < d.rolls; ++k) append(s, d.roll_scores[v * d.rolls + k]);
    const auto rgb = d.fragile[v] ? std::array<uint8_t, 3>{128, 128, 128} : io::viridis(d.value[v]);
    for (uint8_t c : rgb) append(s, c);
    append(s, uint16_t(d.label[v] == 0xffffffffu ? 65535 : d.label[v]));
    append(s, d.fragile[v]);
    append(s, d.p_success[v]);
    append(s, d.best_depth[v]);
  }
  return s;
}

}  // namespace

TEST(MapPlyWriter, ALongMapIsTheLaidOutBytesInWholeVerticesPerPiece) {
  const io::MapPlyData d = sample_map(9001, 3);  // 91-byte vertices: several pieces
  const std::string want = expected_bytes(d);
  EXPECT_TRUE(io::encode_map_ply(d) == want);
  std::string joined;
  size_t pieces = 0;
  const size_t header = want.find("end_header\n") + 11, vertex = 91;
  io::write_map_ply(io::view_of(d), [&](const char* p, size_t n) {
    if (pieces++ > 0) {
      EXPECT_EQ(n % vertex, 0u);  // after the header, whole vertices
    }
    joined.append(p, n);
  });
  EXPECT_GT(pieces, 3u);
  EXPECT_EQ(joined.size(), header + 9001 * vertex);
  EXPECT_TRUE(joined == want);
}

TEST(MapPlyWriter, InconsistentArraysAreRefused) {
  io::MapPlyData d = sample_map(10, 2);
  d.roll_scores.pop_back();
  EXPECT_THROW(io::view_of(d), std::logic_error);
  d = sample_map(10, 2);
  d.best_depth.resize(3);
  EXPECT_THROW(io::encode_map_ply(d), std::logic_error);
}
