// Exporter plugins and what they write: map.ply and grasps.csv against
// grasps.json, --formats, the plain-C run view, atomic output through the
// host's sink, the map pictures, and `graspmap depthmap`.
#include <dirent.h>
#include <gtest/gtest.h>
#include <png.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "graspmap/io/colormap.hpp"
#include "graspmap/io/ortho_starts.hpp"
#include "graspmap/io/voxel_raycast.hpp"
#include "ply_reader.hpp"
#include "run_cli.hpp"

using namespace graspmap;
using nlohmann::json;

namespace {

struct Image {
  uint32_t width = 0, height = 0;
  int channels = 0, depth = 0;
  std::vector<uint16_t> samples;  // row-major, channels per pixel
  uint16_t at(uint32_t x, uint32_t y, int c = 0) const { return samples[(size_t(y) * width + x) * channels + c]; }
};

// Read with libpng itself, independent of the exporter's encoder.
Image read_png(const std::string& path) {
  Image im;
  FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::runtime_error("cannot open " + path);
  png_structp p = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(p);
  if (setjmp(png_jmpbuf(p))) {
    png_destroy_read_struct(&p, &info, nullptr);
    std::fclose(f);
    throw std::runtime_error("corrupt PNG " + path);
  }
  png_init_io(p, f);
  png_read_info(p, info);
  im.width = png_get_image_width(p, info);
  im.height = png_get_image_height(p, info);
  im.depth = png_get_bit_depth(p, info);
  im.channels = png_get_channels(p, info);
  std::vector<uint8_t> row(png_get_rowbytes(p, info));
  for (uint32_t y = 0; y < im.height; ++y) {
    png_read_row(p, row.data(), nullptr);
    for (uint32_t x = 0; x < im.width * uint32_t(im.channels); ++x)
      im.samples.push_back(im.depth == 16 ? uint16_t(row[2 * x] << 8 | row[2 * x + 1]) : row[x]);
  }
  png_destroy_read_struct(&p, &info, nullptr);
  std::fclose(f);
  return im;
}

// A float32 .npy, read from the format description.
std::vector<float> read_npy(const std::string& path, size_t* rows, size_t* cols) {
  std::string b = test::slurp(path);
  if (b.compare(0, 6, "\x93NUMPY") != 0) throw std::runtime_error("not .npy");
  size_t hl = uint8_t(b[8]) | size_t(uint8_t(b[9])) << 8;
  std::string header = b.substr(10, hl);
  EXPECT_NE(header.find("'descr': '<f4'"), std::string::npos) << header;
  EXPECT_NE(header.find("'fortran_order': False"), std::string::npos) << header;
  EXPECT_EQ((10 + hl) % 64, 0u);
  size_t a = header.find("'shape': (") + 10;
  *rows = std::stoul(header.substr(a));
  *cols = std::stoul(header.substr(header.find(',', a) + 1));
  std::vector<float> v(*rows * *cols);
  EXPECT_EQ(b.size(), 10 + hl + v.size() * 4);
  std::memcpy(v.data(), b.data() + 10 + hl, v.size() * 4);
  return v;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream in(s);
  while (std::getline(in, cur, sep)) out.push_back(cur);
  return out;
}

// A CSV line's fields, an empty last one included (grasps.csv leaves a term
// the run did not compute empty).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> f = split(line, ',');
  if (!line.empty() && line.back() == ',') f.emplace_back();
  return f;
}

const std::string kBox = "builtin:box:0.2x0.1x0.06";

}  // namespace

TEST(Exporters, PlyCsvAndJsonAgree) {
  std::string d = test::temp_dir();
  auto r = test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--metric", "1", "--threads", "2", "--formats",
                          "ply,csv,json", "--out", d});
  ASSERT_EQ(r.status, 0) << r.err;
  json j = json::parse(test::slurp(d + "/grasps.json"));
  test::Ply ply = test::read_ply(d + "/map.ply");
  // The box's surface: 20 x 10 x 6 voxels less the 18 x 8 x 4 inside.
  ASSERT_EQ(ply.count, 624u);
  ASSERT_EQ(j["target"]["surface_voxels"].get<size_t>(), 624u);
  std::set<std::tuple<int, int, int>> cells;
  for (size_t v = 0; v < ply.count; ++v) {
    int i = int(std::floor(ply.columns["x"][v] / 0.01)), jj = int(std::floor(ply.columns["y"][v] / 0.01)),
        k = int(std::floor(ply.columns["z"][v] / 0.01));
    EXPECT_TRUE(i >= -10 && i <= 9 && jj >= -5 && jj <= 4 && k >= -3 && k <= 2);
    EXPECT_TRUE(i == -10 || i == 9 || jj == -5 || jj == 4 || k == -3 || k == 2) << "an interior voxel";
    cells.insert({i, jj, k});
    double mx = 0;
    for (int q = 0; q < 4; ++q) mx = std::max(mx, ply.columns["score_r" + std::to_string(q)][v]);
    EXPECT_EQ(ply.columns["score"][v], mx);
    EXPECT_EQ(ply.columns["score_r" + std::to_string(int(ply.columns["best_roll"][v]))][v], mx);
    auto c = io::viridis(mx);
    EXPECT_EQ(ply.columns["green"][v], c[1]);
  }
  EXPECT_EQ(cells.size(), 624u);
  // Every grasp: its voxel's roll score in the map is the grasp's score.
  std::map<std::tuple<int, int, int>, size_t> row_of;
  for (size_t v = 0; v < ply.count; ++v)
    row_of[{int(std::floor(ply.columns["x"][v] / 0.01)), int(std::floor(ply.columns["y"][v] / 0.01)),
            int(std::floor(ply.columns["z"][v] / 0.01))}] = v;
  ASSERT_FALSE(j["grasps"].empty());
  for (const json& g : j["grasps"]) {
    size_t v = row_of.at({g["voxel"][0], g["voxel"][1], g["voxel"][2]});
    EXPECT_EQ(ply.columns["score_r" + std::to_string(g["roll_index"].get<int>())][v], g["score"].get<double>());
  }
  // grasps.csv holds the same numbers, bit for bit.
  std::vector<std::string> lines = split(test::slurp(d + "/grasps.csv"), '\n');
  ASSERT_EQ(lines.size(), j["grasps"].size() + 1);
  std::vector<std::string> head = split(lines[0], ',');
  EXPECT_EQ(head.size(), 31u);
  for (size_t n = 0; n < j["grasps"].size(); ++n) {
    const json& g = j["grasps"][n];
    std::vector<std::string> f = csv_fields(lines[n + 1]);
    ASSERT_EQ(f.size(), head.size());
    std::map<std::string, std::string> row;
    for (size_t c = 0; c < f.size(); ++c) row[head[c]] = f[c];
    EXPECT_EQ(std::stoi(row["rank"]), g["rank"].get<int>());
    EXPECT_EQ(std::strtod(row["score"].c_str(), nullptr), g["score"].get<double>());
    EXPECT_EQ(std::strtod(row["x"].c_str(), nullptr), g["position"][0].get<double>());
    EXPECT_EQ(std::strtod(row["closing_y"].c_str(), nullptr), g["closing"][1].get<double>());
    EXPECT_EQ(std::strtod(row["qw"].c_str(), nullptr), g["quaternion_wxyz"][0].get<double>());
    EXPECT_EQ(std::stoi(row["voxel_k"]), g["voxel"][2].get<int>());
    EXPECT_EQ(std::stoul(row["region_occupied"]), g["terms"]["region_occupied"].get<unsigned long>());
    EXPECT_EQ(row["hits"], "");  // metric 1 walks no jaw rays
  }
  // Only the asked formats, and the summary says where each went.
  EXPECT_FALSE(std::ifstream(d + "/map.ot"));
  EXPECT_FALSE(std::ifstream(d + "/map.png"));
  for (const char* f : {"/map.ply", "/grasps.csv", "/grasps.json"}) EXPECT_NE(r.out.find(d + f), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("624 surface voxels"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("candidates/s"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("rank  score"), std::string::npos) << r.out;
}

TEST(Exporters, FormatsAreCheckedAndListed) {
  std::string d = test::temp_dir();
  auto r = test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--formats", "ply,gif", "--out", d});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("unknown output format 'gif'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ply"), std::string::npos) << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  EXPECT_FALSE(std::ifstream(d + "/map.ply"));
  auto p = test::run_cli({"plugins"});
  ASSERT_EQ(p.status, 0);
  EXPECT_NE(p.out.find("exporters"), std::string::npos);
  for (const char* f : {"format ply", "format ot", "format json", "format csv", "format png"})
    EXPECT_NE(p.out.find(f), std::string::npos) << f << "\n" << p.out;
}

TEST(Exporters, RunViewReachesAPluginWrittenInC) {
  std::string d = test::temp_dir();
  auto r = test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--metric", "7", "--rolls", "6", "--plugin-dir",
                          GRASPMAP_TEST_EXPORTER_DIR, "--formats", "summary,json", "--out", d, "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  json j = json::parse(test::slurp(d + "/grasps.json"));
  std::string s = test::slurp(d + "/summary.txt");
  EXPECT_NE(s.find("metric superimposition+coplanarity 7\n"), std::string::npos) << s;
  EXPECT_NE(s.find("rolls 6\nvoxels 624\ngrasps " + std::to_string(j["grasps"].size()) + "\n"), std::string::npos) << s;
  EXPECT_NE(s.find("gripper robotiq-2f85 0.0835"), std::string::npos) << s;
  EXPECT_NE(s.find("params 6\n"), std::string::npos) << s;
  EXPECT_NE(s.find("folder " + d + "\n"), std::string::npos) << s;
  char line[256];
  const json& g = j["grasps"][0];
  std::snprintf(line, sizeof line, "grasp 1 %.17g %d %d %d %u %.17g %.17g\n", g["score"].get<double>(),
                g["voxel"][0].get<int>(), g["voxel"][1].get<int>(), g["voxel"][2].get<int>(),
                g["roll_index"].get<unsigned>(), g["score"].get<double>(), g["position"][0].get<double>());
  EXPECT_NE(s.find(line), std::string::npos) << line << "\n" << s;
}

TEST(Exporters, AFailingExporterLeavesNoFileBehind) {
  std::string d = test::temp_dir();
  std::ofstream(d + "/grasps.json") << "old";
  auto r = test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--plugin-dir", GRASPMAP_TEST_EXPORTER_DIR,
                          "--formats", "fail,json", "--out", d, "--quiet"});
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("refusing on purpose"), std::string::npos) << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  EXPECT_FALSE(std::ifstream(d + "/partial.txt"));
  EXPECT_EQ(test::slurp(d + "/grasps.json"), "old");
  // No temporary left over either: the folder holds only the old file.
  DIR* dir = opendir(d.c_str());
  ASSERT_NE(dir, nullptr);
  std::vector<std::string> names;
  while (dirent* e = readdir(dir))
    if (std::string(e->d_name) != "." && std::string(e->d_name) != "..") names.push_back(e->d_name);
  closedir(dir);
  EXPECT_EQ(names, std::vector<std::string>{"grasps.json"});
}

TEST(Exporters, PicturesHaveTheirSizeAndScoreColours) {
  std::string d = test::temp_dir();
  auto r = test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--metric", "1", "--formats", "png,ply", "--out",
                          d, "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  test::Ply ply = test::read_ply(d + "/map.ply");
  // Colours of the top face's voxels (k = 2): the top view sees them square on.
  std::set<std::array<uint16_t, 3>> top;
  for (size_t v = 0; v < ply.count; ++v)
    if (std::floor(ply.columns["z"][v] / 0.01) == 2) {
      auto c = io::viridis(ply.columns["score"][v]);
      top.insert({c[0], c[1], c[2]});
    }
  ASSERT_FALSE(top.empty());
  for (const char* f : {"map.png", "map_front.png", "map_side.png", "map_top.png"}) {
    Image im = read_png(d + "/" + f);
    EXPECT_EQ(im.width, 1280u) << f;
    EXPECT_EQ(im.height, 900u) << f;
    EXPECT_EQ(im.channels, 3) << f;
    EXPECT_EQ(im.depth, 8) << f;
  }
  Image im = read_png(d + "/map_top.png");
  // A window around the middle of the render area (1130 x 838 below a 62-pixel title).
  size_t surface = 0, window = 0;
  for (uint32_t y = 481 - 60; y < 481 + 60; ++y)
    for (uint32_t x = 565 - 120; x < 565 + 120; ++x, ++window)
      surface += top.count({im.at(x, y, 0), im.at(x, y, 1), im.at(x, y, 2)});
  EXPECT_GT(double(surface), 0.8 * double(window)) << surface << " of " << window;
  // The background is where there is no surface; the colour bar runs from viridis(0) to viridis(1).
  EXPECT_EQ(im.at(5, 100, 0), 250);
  auto c0 = io::viridis(0), c1 = io::viridis(1);
  bool low = false, high = false;
  for (uint32_t y = 62; y < 900; ++y) {
    low |= im.at(1183, y, 0) == c0[0] && im.at(1183, y, 1) == c0[1] && im.at(1183, y, 2) == c0[2];
    high |= im.at(1183, y, 0) == c1[0] && im.at(1183, y, 1) == c1[1] && im.at(1183, y, 2) == c1[2];
  }
  EXPECT_TRUE(low && high);
}

// The title names the target's file, not its folders: the same file under a
// short and under a deep path gives the same pictures, bit for bit, and a
// name too long for the line is drawn smaller or cut, never past the edge.
TEST(Exporters, PictureTitlesNameTheFileAndFit) {
  std::string d = test::temp_dir();
  auto p = test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--metric", "1", "--formats", "ot", "--out",
                          d + "/plan", "--quiet"});
  ASSERT_EQ(p.status, 0) << p.err;
  const std::string name = "a_target_whose_file_name_alone_is_longer_than_the_title_line_of_the_pictures_can_hold_"
                           "at_its_usual_size_of_nineteen_pixels_and_more.ot";
  const std::string deep = d + "/one/folder/inside/another/and/another/still/deeper/than/any/title/could/show";
  ASSERT_EQ(std::system(("mkdir -p " + deep + " " + d + "/short").c_str()), 0);
  std::string ot = test::slurp(d + "/plan/map.ot");
  std::ofstream(deep + "/" + name, std::ios::binary) << ot;
  std::ofstream(d + "/short/" + name, std::ios::binary) << ot;
  for (const std::string& dir : {deep, d + "/short"}) {
    auto r = test::run_cli({"plan", "--target", dir + "/" + name, "--metric", "1", "--formats", "png", "--out",
                            dir + "/out", "--quiet"});
    ASSERT_EQ(r.status, 0) << r.err;
  }
  for (const char* f : {"map.png", "map_front.png", "map_side.png", "map_top.png"}) {
    EXPECT_EQ(test::slurp(deep + "/out/" + f), test::slurp(d + "/short/out/" + f)) << f;
    Image im = read_png(deep + "/out/" + f);
    size_t ink = 0, past_edge = 0;
    for (uint32_t y = 0; y < 60; ++y)
      for (uint32_t x = 0; x < im.width; ++x) {
        bool background = im.at(x, y, 0) == 250 && im.at(x, y, 1) == 250 && im.at(x, y, 2) == 250;
        ink += !background;
        past_edge += !background && x >= im.width - 16;
      }
    EXPECT_GT(ink, 2000u) << f << ": no title drawn";
    EXPECT_EQ(past_edge, 0u) << f << ": the title runs into the right margin";
  }
}

// The best grasps are drawn as markers of a fixed size in pixels, so that on
// a target 20 times the gripper's width the first one is as easy to find as
// on a small one: its ring and numbered label, in rank 1's red, cover
// hundreds of pixels in every view.
TEST(Exporters, PictureMarkersKeepTheirSizeOnALargeTarget) {
  std::string d = test::temp_dir();
  auto r = test::run_cli({"plan", "--target", "builtin:box:4x2x1.2", "--leaf", "0.04", "--gripper", "simple",
                          "--formats", "png,json", "--out", d, "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  json g = json::parse(test::slurp(d + "/grasps.json"));
  ASSERT_GE(g["grasps"].size(), 2u);
  ASSERT_LT(double(g["gripper"]["width"]), 4.0 / 20);
  for (const char* f : {"map.png", "map_front.png", "map_side.png", "map_top.png"}) {
    Image im = read_png(d + "/" + f);
    size_t red = 0, white = 0;
    for (uint32_t y = 62; y < im.height; ++y)
      for (uint32_t x = 0; x < 1130; ++x) {
        red += im.at(x, y, 0) == 228 && im.at(x, y, 1) == 26 && im.at(x, y, 2) == 28;
        white += im.at(x, y, 0) == 255 && im.at(x, y, 1) == 255 && im.at(x, y, 2) == 255;
      }
    EXPECT_GT(red, 250u) << f;
    EXPECT_GT(white, 20u) << f << ": the labels carry no number";
  }
}

TEST(Depthmap, PlaneAtAKnownDistance) {
  std::string d = test::temp_dir();
  // A 1 x 1 m plate 2 cm thick, top face at z = 0.01; the camera 0.5 m above it, looking down.
  auto r = test::run_cli({"depthmap", "--target", "builtin:box:1x1x0.02", "--leaf", "0.01", "--camera", "phoxi",
                          "--eye", "0", "0", "0.51", "--look-at", "0", "0", "0", "--up", "0", "1", "0", "--out", d});
  ASSERT_EQ(r.status, 0) << r.err;
  size_t rows = 0, cols = 0;
  std::vector<float> depth = read_npy(d + "/depth.npy", &rows, &cols);
  ASSERT_EQ(rows, 386u);
  ASSERT_EQ(cols, 516u);
  for (float z : depth) ASSERT_NEAR(z, 0.5, 1e-6);  // the plate fills the view: every pixel valid
  Image mm = read_png(d + "/depth.png"), mask = read_png(d + "/mask.png");
  EXPECT_EQ(mm.depth, 16);
  EXPECT_EQ(mm.width, 516u);
  EXPECT_EQ(mm.height, 386u);
  EXPECT_EQ(mask.depth, 8);
  for (size_t p = 0; p < depth.size(); ++p) ASSERT_EQ(mm.samples[p], 500);
  for (uint16_t m : mask.samples) ASSERT_EQ(m, 255);
  json intr = json::parse(test::slurp(d + "/camera.intr"));
  for (const char* k : {"_frame", "_fx", "_fy", "_cx", "_cy", "_skew", "_height", "_width", "_K"})
    EXPECT_TRUE(intr.contains(k)) << k;
  EXPECT_EQ(intr["_frame"], "phoxi");
  EXPECT_EQ(intr["_fx"].get<double>(), 552.5);
  EXPECT_EQ(intr["_fy"].get<double>(), 552.5);
  EXPECT_EQ(intr["_cx"].get<double>(), 255.5);
  EXPECT_EQ(intr["_cy"].get<double>(), 191.75);
  EXPECT_EQ(intr["_width"].get<int>(), 516);
  EXPECT_EQ(intr["_height"].get<int>(), 386);
  EXPECT_EQ(intr["_K"][0][2].get<double>(), 255.5);
  EXPECT_EQ(intr["_K"][2][2].get<double>(), 1.0);
  EXPECT_NE(r.out.find("199176 of 199176 pixels"), std::string::npos) << r.out;
}

TEST(Depthmap, PartialViewAndPoseGiveTheSameDepth) {
  std::string d = test::temp_dir();
  // A 20 cm plate seen from 0.5 m: only the middle of the image sees it.
  auto a = test::run_cli({"depthmap", "--target", "builtin:box:0.2x0.2x0.02", "--leaf", "0.01", "--eye", "0", "0",
                          "0.51", "--look-at", "0", "0", "0", "--up", "0", "1", "0", "--out", d + "/a", "--quiet"});
  ASSERT_EQ(a.status, 0) << a.err;
  // The same camera as a pose: camera axes x = +X, y = -Y, z = -Z, a half turn about x.
  auto b = test::run_cli({"depthmap", "--target", "builtin:box:0.2x0.2x0.02", "--leaf", "0.01", "--pose", "0", "0",
                          "0.51", "0", "1", "0", "0", "--out", d + "/b", "--quiet"});
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(test::slurp(d + "/a/depth.npy"), test::slurp(d + "/b/depth.npy"));
  size_t rows = 0, cols = 0;
  std::vector<float> depth = read_npy(d + "/a/depth.npy", &rows, &cols);
  Image mask = read_png(d + "/a/mask.png");
  size_t valid = 0;
  for (size_t p = 0; p < depth.size(); ++p) {
    if (mask.samples[p]) {
      ++valid;
      ASSERT_NEAR(depth[p], 0.5, 1e-6);
    } else {
      ASSERT_EQ(depth[p], 0.0f);
    }
  }
  // 0.2 m at 0.5 m with f = 552.5 px: about 221 x 221 pixels.
  EXPECT_GT(valid, 215u * 215u);
  EXPECT_LT(valid, 227u * 227u);
  EXPECT_EQ(mask.at(0, 0), 0);
  EXPECT_EQ(mask.at(258, 193), 255);
  // Bad requests: one line, status 1 or 2.
  auto bad = test::run_cli({"depthmap", "--target", "builtin:box", "--camera", "nosuch", "--eye", "0", "0", "1",
                            "--look-at", "0", "0", "0", "--out", d + "/c"});
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("phoxi"), std::string::npos) << bad.err;
  auto nopose = test::run_cli({"depthmap", "--target", "builtin:box", "--out", d + "/c"});
  EXPECT_EQ(nopose.status, 1);
  EXPECT_NE(nopose.err.find("--eye"), std::string::npos) << nopose.err;
  auto malformed = test::run_cli({"depthmap", "--eye", "0", "zero"});
  EXPECT_EQ(malformed.status, 2);
}

TEST(VoxelRaycast, AgreesWithBruteForceOnRandomRays) {
  // Random voxels (some far apart, so that empty blocks are skipped) and random rays.
  uint64_t s = 12345;
  auto rnd = [&] { return (s = s * 6364136223846793005ull + 1442695040888963407ull) >> 11; };
  auto uni = [&] { return double(rnd()) / double(1ull << 53); };
  std::vector<Index3> voxels;
  std::set<std::tuple<int, int, int>> seen;
  while (voxels.size() < 400) {
    Index3 v{int32_t(rnd() % 40) - 20, int32_t(rnd() % 30) - 10, int32_t(rnd() % 25) - 5};
    if (rnd() % 8 == 0) v.i += 60;  // a far cluster
    if (seen.insert({v.i, v.j, v.k}).second) voxels.push_back(v);
  }
  const double h = 0.01;
  io::VoxelScene scene(voxels, h);
  size_t hits = 0;
  for (int n = 0; n < 3000; ++n) {
    Vec3 o{uni() * 1.4 - 0.4, uni() * 0.6 - 0.3, uni() * 0.5 - 0.2};
    Vec3 d{uni() - 0.5, uni() - 0.5, uni() - 0.5};
    if (n % 3 == 0) o = o + (-2.0) * d;  // many start outside the bounding box
    if (n % 2 == 0) {                     // half aimed at a voxel
      const Index3& t = voxels[rnd() % voxels.size()];
      d = Vec3{(t.i + uni()) * h, (t.j + uni()) * h, (t.k + uni()) * h} - o;
    }
    double best = INFINITY;
    size_t arg = 0;
    for (size_t v = 0; v < voxels.size(); ++v) {  // slab test against every voxel
      double t0 = 0, t1 = INFINITY;
      const double lo[3] = {voxels[v].i * h, voxels[v].j * h, voxels[v].k * h}, O[3] = {o.x, o.y, o.z},
                   D[3] = {d.x, d.y, d.z};
      for (int a = 0; a < 3; ++a) {
        double ta = (lo[a] - O[a]) / D[a], tb = (lo[a] + h - O[a]) / D[a];
        if (ta > tb) std::swap(ta, tb);
        t0 = std::max(t0, ta), t1 = std::min(t1, tb);
      }
      if (t0 <= t1 && t0 < best) best = t0, arg = v;
    }
    io::RayHit hit = scene.cast(o, d);
    ASSERT_EQ(hit.hit, std::isfinite(best)) << n;
    if (!hit.hit) continue;
    ++hits;
    EXPECT_NEAR(hit.t, best, 1e-9) << n;
    EXPECT_EQ(hit.index, arg) << n;
  }
  EXPECT_GT(hits, 1200u);
}

TEST(Depthmap, AMapOtGivesTheDepthOfItsTarget) {
  std::string d = test::temp_dir();
  auto p = test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--metric", "1", "--formats", "ot", "--out",
                          d + "/plan", "--quiet"});
  ASSERT_EQ(p.status, 0) << p.err;
  const std::vector<std::string> cam = {"--camera", "primesense", "--eye", "0.3", "-0.4", "0.35", "--look-at", "0",
                                        "0", "0", "--quiet"};
  std::vector<std::string> a = {"depthmap", "--target", kBox, "--leaf", "0.01", "--out", d + "/a"};
  std::vector<std::string> b = {"depthmap", "--target", d + "/plan/map.ot", "--out", d + "/b"};
  a.insert(a.end(), cam.begin(), cam.end());
  b.insert(b.end(), cam.begin(), cam.end());
  auto ra = test::run_cli(a), rb = test::run_cli(b);
  ASSERT_EQ(ra.status, 0) << ra.err;
  ASSERT_EQ(rb.status, 0) << rb.err;
  // The map holds the surface voxels, which hide the same faces as the solid box.
  EXPECT_EQ(test::slurp(d + "/a/depth.npy"), test::slurp(d + "/b/depth.npy"));
  size_t rows = 0, cols = 0;
  std::vector<float> depth = read_npy(d + "/b/depth.npy", &rows, &cols);
  EXPECT_EQ(rows, 480u);
  EXPECT_EQ(cols, 640u);
  size_t valid = 0;
  for (float z : depth) valid += z > 0;
  EXPECT_GT(valid, 1000u);
  json intr = json::parse(test::slurp(d + "/b/camera.intr"));
  EXPECT_EQ(intr["_frame"], "primesense");
  EXPECT_EQ(intr["_fx"].get<double>(), 525.0);
}

// A mesh is ray cast against its own triangles: a tilted plane z = 0.2 x
// seen from (0, 0, 1) looking down has, at pixel ray (a, b, 1) in the camera
// frame (world x = t a, z = 1 - t), the z-depth t = 1 / (1 + 0.2 a) exactly,
// which no voxelisation would give.
TEST(Depthmap, AMeshIsCastExactlyAgainstItsTriangles) {
  std::string d = test::temp_dir();
  {
    std::ofstream obj(d + "/tilted.obj");
    obj << "v -2 -2 -0.4\nv 2 -2 0.4\nv 2 2 0.4\nv -2 2 -0.4\nf 1 2 3\nf 1 3 4\n";
  }
  auto r = test::run_cli({"depthmap", "--target", d + "/tilted.obj", "--camera", "phoxi", "--eye", "0", "0", "1",
                          "--look-at", "0", "0", "0", "--up", "0", "1", "0", "--out", d + "/out"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("exact ray cast"), std::string::npos) << r.out;
  size_t rows = 0, cols = 0;
  std::vector<float> depth = read_npy(d + "/out/depth.npy", &rows, &cols);
  ASSERT_EQ(rows, 386u);
  ASSERT_EQ(cols, 516u);
  for (size_t v = 0; v < rows; ++v)
    for (size_t u = 0; u < cols; ++u) {
      // Camera x is world +x here (y down = world -y, z forward = world -z).
      double a = (double(u) - 255.5) / 552.5;
      ASSERT_FLOAT_EQ(depth[v * cols + u], float(1.0 / (1.0 + 0.2 * a))) << u << "," << v;
    }
  // The same mesh through its voxels is only right to about a leaf.
  auto rv = test::run_cli({"depthmap", "--target", d + "/tilted.obj", "--from-voxels", "--leaf", "0.01", "--eye",
                           "0", "0", "1", "--look-at", "0", "0", "0", "--up", "0", "1", "0", "--out", d + "/vox",
                           "--quiet"});
  ASSERT_EQ(rv.status, 0) << rv.err;
  std::vector<float> vdepth = read_npy(d + "/vox/depth.npy", &rows, &cols);
  double worst = 0;
  for (size_t p = 0; p < depth.size(); ++p) {
    ASSERT_GT(vdepth[p], 0.0f);
    worst = std::max(worst, std::fabs(double(vdepth[p]) - double(depth[p])));
  }
  EXPECT_GT(worst, 1e-4);
  EXPECT_LT(worst, 0.02);
}

TEST(VoxelRaycast, SplattedStartsGiveTheHitsOfAWalkFromTheOrigin) {
  // An asymmetric scene: a slab that hides what lies behind it, scattered
  // voxels, a far cluster; cameras along the axes (rays parallel to cell
  // faces) and oblique ones, at scales where a voxel is smaller and larger
  // than a pixel.
  uint64_t s = 987654321;
  auto rnd = [&] { return (s = s * 6364136223846793005ull + 1442695040888963407ull) >> 11; };
  auto uni = [&] { return double(rnd()) / double(1ull << 53); };
  std::vector<Index3> voxels;
  std::set<std::tuple<int, int, int>> seen;
  auto add = [&](Index3 v) {
    if (seen.insert({v.i, v.j, v.k}).second) voxels.push_back(v);
  };
  for (int i = -6; i < 9; ++i)
    for (int k = -2; k < 5; ++k) add({i, 3, k});
  while (voxels.size() < 420) {
    Index3 v{int32_t(rnd() % 30) - 12, int32_t(rnd() % 20) - 8, int32_t(rnd() % 16) - 5};
    if (rnd() % 9 == 0) v.i += 45;
    add(v);
  }
  const double h = 0.01;
  io::VoxelScene scene(voxels, h);
  std::vector<int32_t> ijk;
  for (const Index3& v : voxels) ijk.insert(ijk.end(), {v.i, v.j, v.k});
  const Vec3 mid = 0.5 * (scene.lo() + scene.hi());
  struct Look {
    Vec3 towards_eye, up;
    double metres_per_pixel;
  };
  std::vector<Look> looks = {{{1, -1.3, 0.9}, {0, 0, 1}, 0.0071}, {{0, -1, 0}, {0, 0, 1}, 0.0093},
                             {{1, 0, 0}, {0, 0, 1}, 0.0102},      {{0, 0, 1}, {0, 1, 0}, 0.0087},
                             {{1, -1.3, 0.9}, {0, 0, 1}, 0.0013}, {{0, 0, -1}, {1, 0, 0}, 0.0021}};
  for (int n = 0; n < 3; ++n) looks.push_back({{uni() - 0.5, uni() - 0.5, uni() - 0.5}, {0, 0, 1}, 0.004 + 0.01 * uni()});
  size_t hits = 0, skipped = 0, covered_misses = 0;
  for (size_t l = 0; l < looks.size(); ++l) {
    io::OrthoCamera cam;
    cam.width = 97, cam.height = 71;
    cam.z = normalized(-1.0 * looks[l].towards_eye);
    cam.y = normalized(-1.0 * (looks[l].up - dot(looks[l].up, cam.z) * cam.z));
    cam.x = cross(cam.y, cam.z);
    cam.centre = mid + (0.013 * double(l)) * cam.x;  // off centre: part of the scene leaves the picture
    cam.s = looks[l].metres_per_pixel;
    cam.far = norm(scene.hi() - scene.lo()) + h;
    const std::vector<double> start = io::ortho_start_depths(cam, ijk.data(), voxels.size(), h);
    ASSERT_EQ(start.size(), size_t(cam.width) * size_t(cam.height));
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x) {
        const Vec3 o = cam.origin(x + 0.5, y + 0.5), d = cam.z;
        const double O[3] = {o.x, o.y, o.z}, D[3] = {d.x, d.y, d.z};
        // Brute force: the slab test against every voxel, faces parallel to
        // the ray holding the ray on their low side only, as cells do.
        auto entry = [&](const Index3& v) {
          const double lo[3] = {v.i * h, v.j * h, v.k * h};
          double t0 = 0, t1 = INFINITY;
          for (int a = 0; a < 3; ++a) {
            if (D[a] == 0) {
              if (O[a] < lo[a] || O[a] >= lo[a] + h) return double(INFINITY);
              continue;
            }
            double ta = (lo[a] - O[a]) / D[a], tb = (lo[a] + h - O[a]) / D[a];
            if (ta > tb) std::swap(ta, tb);
            t0 = std::max(t0, ta), t1 = std::min(t1, tb);
          }
          return t0 <= t1 ? t0 : double(INFINITY);
        };
        double best = INFINITY;
        for (const Index3& v : voxels) best = std::min(best, entry(v));
        const io::RayHit whole = scene.cast(o, d);
        const double t_start = start[size_t(y) * size_t(cam.width) + size_t(x)];
        ASSERT_EQ(whole.hit, std::isfinite(best)) << l << " " << x << " " << y;
        if (!std::isfinite(t_start)) {
          EXPECT_FALSE(whole.hit) << l << " " << x << " " << y;
          ++skipped;
          continue;
        }
        EXPECT_LT(t_start, best - h) << l << " " << x << " " << y;
        const io::RayHit part = scene.cast(o, d, t_start);
        ASSERT_EQ(part.hit, whole.hit) << l << " " << x << " " << y;
        if (!whole.hit) {
          ++covered_misses;  // a shadow's spare pixel, or a ray between voxels
          continue;
        }
        ++hits;
        EXPECT_EQ(part.t, whole.t) << l << " " << x << " " << y;  // the same bits
        EXPECT_EQ(part.index, whole.index) << l << " " << x << " " << y;
        EXPECT_EQ(part.axis, whole.axis) << l << " " << x << " " << y;
        EXPECT_NEAR(whole.t, best, 1e-9);
        EXPECT_NEAR(entry(voxels[whole.index]), best, 1e-9);  // one of the nearest voxels
      }
  }
  EXPECT_GT(hits, 3000u) << hits;
  EXPECT_GT(skipped, 5000u) << skipped;
  EXPECT_GT(covered_misses, 300u) << covered_misses;
}
