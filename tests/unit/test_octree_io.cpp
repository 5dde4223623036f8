// OctoMap .bt/.ot reading (validated, then liboctomap), writing by key, and
// AtomicFile. liboctomap itself is the oracle for what a file holds.
#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>
#include <stdlib.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "graspmap/io/atomic_file.hpp"
#include "graspmap/io/octree_read.hpp"
#include "graspmap/io/octree_stream.hpp"
#include "graspmap/io/octree_write.hpp"
#include "plugin_test_util.hpp"

namespace fs = std::filesystem;
using graspmap::Index3;
using graspmap::VoxelSet;
namespace gio = graspmap::io;

namespace {

using Voxel = std::array<int32_t, 3>;
using Cube = std::tuple<int32_t, int32_t, int32_t, uint32_t>;  // min index, edge

// A fresh directory per test, removed afterwards: fixtures never touch the repo.
struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "graspmap_octree_XXXXXX").string();
    if (!mkdtemp(&tmpl[0])) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string file(const std::string& name) const { return (path / name).string(); }
  std::vector<std::string> entries() const {
    std::vector<std::string> v;
    for (auto& e : fs::directory_iterator(path)) v.push_back(e.path().filename().string());
    return v;
  }
};

// Unlinks first: ext4 flushes a file truncated and rewritten in place to
// disk on close, which made the many-fixture tests slow.
void put(const std::string& path, const std::string& bytes) {
  std::error_code ec;
  fs::remove(path, ec);
  std::ofstream(path, std::ios::binary) << bytes;
}
std::string get(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::set<Voxel> expand(const VoxelSet& s) {
  std::set<Voxel> out;
  for (const auto& b : s.boxes)
    for (uint32_t k = 0; k < b.size[2]; ++k)
      for (uint32_t j = 0; j < b.size[1]; ++j)
        for (uint32_t i = 0; i < b.size[0]; ++i)
          out.insert({b.min.i + int32_t(i), b.min.j + int32_t(j), b.min.k + int32_t(k)});
  return out;
}

std::set<Voxel> as_set(const std::vector<Index3>& v) {
  std::set<Voxel> out;
  for (const auto& x : v) out.insert({x.i, x.j, x.k});
  return out;
}

// What liboctomap itself says the tree holds: occupied leaves as cubes.
template <class Tree>
std::vector<Cube> library_cubes(const Tree& t) {
  std::vector<Cube> out;
  for (auto it = t.begin_leafs(), end = t.end_leafs(); it != end; ++it) {
    if (!t.isNodeOccupied(*it)) continue;
    octomap::OcTreeKey k = it.getIndexKey();
    out.emplace_back(int32_t(k[0]) - 32768, int32_t(k[1]) - 32768, int32_t(k[2]) - 32768,
                     1u << (16 - it.getDepth()));
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::set<Voxel> expand(const std::vector<Cube>& cubes) {
  VoxelSet s;
  for (auto& [i, j, k, e] : cubes) {
    graspmap::VoxelBox b;
    b.min = {i, j, k};
    b.size[0] = b.size[1] = b.size[2] = e;
    s.boxes.push_back(b);
  }
  return expand(s);
}

std::vector<Cube> cubes_of(const VoxelSet& s) {
  std::vector<Cube> out;
  for (const auto& b : s.boxes) {
    EXPECT_TRUE(b.size[0] == b.size[1] && b.size[1] == b.size[2]);
    out.emplace_back(b.min.i, b.min.j, b.min.k, b.size[0]);
  }
  std::sort(out.begin(), out.end());
  return out;
}

octomap::OcTreeKey key(int32_t i, int32_t j, int32_t k) {
  return octomap::OcTreeKey(uint16_t(i + 32768), uint16_t(j + 32768), uint16_t(k + 32768));
}

std::vector<Index3> random_voxels(std::mt19937& rng, int n, Index3 base, int span) {
  std::uniform_int_distribution<int> d(0, span - 1);
  std::vector<Index3> v;
  for (int x = 0; x < n; ++x) v.push_back({base.i + d(rng), base.j + d(rng), base.k + d(rng)});
  return v;
}

// The message is one line and names the file.
void expect_refused(const std::string& path, const std::string& what_part = "") {
  try {
    gio::read_octree_file(path);
    ADD_FAILURE() << "accepted " << path;
  } catch (const std::runtime_error& e) {
    std::string m = e.what();
    EXPECT_NE(m.find(path), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    if (!what_part.empty()) {
      EXPECT_NE(m.find(what_part), std::string::npos) << m;
    }
  }
}

std::string bt_header(uint64_t size, const std::string& res = "0.1", const std::string& id = "OcTree") {
  return "# Octomap OcTree binary file\n# a comment\n#\nid " + id + "\nsize " + std::to_string(size) +
         "\nres " + res + "\ndata\n";
}
std::string ot_header(uint64_t size, const std::string& res = "0.1", const std::string& id = "OcTree") {
  return "# Octomap OcTree file\n# a comment\n#\nid " + id + "\nsize " + std::to_string(size) +
         "\nres " + res + "\ndata\n";
}

// A .bt chain: the root and `inner` nested inner nodes (child 0 each), then
// one occupied leaf, at depth inner + 1.
std::string bt_chain(int inner) {
  std::string data;
  for (int d = 0; d < inner + 1; ++d) data += d < inner ? std::string("\x03\x00", 2) : std::string("\x02\x00", 2);
  return bt_header(uint64_t(inner) + 2) + data;
}

// An .ot OcTree chain of `nodes` nodes, each the only child of the one above;
// the last is an occupied leaf at depth nodes - 1.
std::string ot_chain(int nodes) {
  std::string data;
  for (int d = 0; d < nodes; ++d) {
    float v = 2.0f;
    data.append(reinterpret_cast<const char*>(&v), 4);
    data.push_back(d + 1 < nodes ? '\x01' : '\x00');
  }
  return ot_header(uint64_t(nodes)) + data;
}

}  // namespace

// ---- the real file ----------------------------------------------------------

TEST(OctreeRead, Geb079MatchesLiboctomap) {
  const std::string path = GRASPMAP_SHARED_DATA "/octomap/geb079.bt";
  if (!fs::exists(path)) GTEST_SKIP() << "shared data file " << path << " is absent; skipping";
  auto t0 = std::chrono::steady_clock::now();
  gio::OctreeReadResult r;
  VoxelSet s = gio::read_octree_file(path, &r);
  double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_DOUBLE_EQ(s.leaf, 0.08);
  EXPECT_EQ(r.nodes, 532566u);
  EXPECT_EQ(s.info["format"], "bt");
  EXPECT_EQ(s.info["octree_type"], "OcTree");

  octomap::OcTree lib(0.1);
  ASSERT_TRUE(lib.readBinary(path));
  std::vector<Cube> want = library_cubes(lib);
  uint64_t voxels = 0;
  for (auto& c : want) voxels += uint64_t(std::get<3>(c)) * std::get<3>(c) * std::get<3>(c);
  EXPECT_EQ(r.occupied_voxels, voxels);
  EXPECT_EQ(r.occupied_leaves, want.size());
  EXPECT_EQ(cubes_of(s), want);
  std::cout << "[ geb079  ] resolution " << s.leaf << ", " << r.occupied_leaves << " occupied leaves, "
            << r.occupied_voxels << " occupied finest-level voxels, loaded in " << secs << " s\n";
}

// ---- round trips -------------------------------------------------------------

TEST(OctreeRoundTrip, WriteBinaryOctree) {
  TempDir dir;
  std::mt19937 rng(7);
  std::vector<Index3> v = random_voxels(rng, 3000, {-20, -5, 3}, 24);
  // The index range's corners.
  v.push_back({-32768, -32768, -32768});
  v.push_back({32767, 32767, 32767});
  v.push_back({-1, 0, -1});
  const std::string path = dir.file("random.bt");
  gio::write_binary_octree(path, 0.0125, v);
  gio::OctreeReadResult r;
  VoxelSet s = gio::read_octree_file(path, &r);
  EXPECT_DOUBLE_EQ(s.leaf, 0.0125);
  EXPECT_EQ(expand(s), as_set(v));
  EXPECT_EQ(r.occupied_voxels, as_set(v).size());
}

TEST(OctreeRoundTrip, BinaryBytesEqualLiboctomaps) {
  TempDir dir;
  std::mt19937 rng(23);
  std::vector<Index3> v = random_voxels(rng, 2000, {-6, -6, -6}, 12);  // dense: pruning happens
  octomap::OcTree lib(0.25);  // prints identically at 6 and 17 digits
  for (const Index3& x : v) lib.updateNode(key(x.i, x.j, x.k), true, true);
  lib.updateInnerOccupancy();
  std::ostringstream want;
  ASSERT_TRUE(lib.writeBinary(want));
  gio::write_binary_octree(dir.file("ours.bt"), 0.25, v);
  EXPECT_EQ(get(dir.file("ours.bt")), want.str());
}

TEST(OctreeRoundTrip, ResolutionKeepsEveryDigit) {
  TempDir dir;
  const double leaf = 0.012345678901234567;
  gio::write_binary_octree(dir.file("a.bt"), leaf, {{1, 2, 3}});
  gio::write_color_octree(dir.file("a.ot"), leaf, {{1, 2, 3}}, {{{1, 2, 3}}});
  EXPECT_EQ(gio::read_octree_file(dir.file("a.bt")).leaf, leaf);
  EXPECT_EQ(gio::read_octree_file(dir.file("a.ot")).leaf, leaf);
}

TEST(OctreeRoundTrip, WrittenByLiboctomap) {
  TempDir dir;
  std::mt19937 rng(11);
  octomap::OcTree tree(0.05);
  std::bernoulli_distribution occ(0.7);
  for (const Index3& x : random_voxels(rng, 4000, {-8, -8, -8}, 16))
    tree.updateNode(key(x.i, x.j, x.k), occ(rng));  // eager: the library prunes as it goes
  std::set<Voxel> want = expand(library_cubes(tree));
  ASSERT_FALSE(want.empty());

  ASSERT_TRUE(tree.writeBinary(dir.file("lib.bt")));
  EXPECT_EQ(expand(gio::read_octree_file(dir.file("lib.bt"))), want);

  ASSERT_TRUE(tree.write(dir.file("lib.ot")));
  gio::OctreeReadResult r;
  VoxelSet full = gio::read_octree_file(dir.file("lib.ot"), &r);
  EXPECT_EQ(full.info["format"], "ot");
  EXPECT_EQ(expand(full), want);
}

TEST(OctreeRoundTrip, PrunedBlocksComeBackAsCubes) {
  TempDir dir;
  octomap::OcTree tree(0.1);
  // A 2x2x2 block at even indices and a 4x4x4 block at multiples of 4.
  for (int k = 0; k < 2; ++k)
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) tree.updateNode(key(6 + i, -2 + j, 10 + k), true);
  for (int k = 0; k < 4; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 4; ++i) tree.updateNode(key(-8 + i, 4 + j, -4 + k), true);
  ASSERT_TRUE(tree.writeBinary(dir.file("blocks.bt")));
  VoxelSet s = gio::read_octree_file(dir.file("blocks.bt"));
  std::vector<Cube> want = {Cube{-8, 4, -4, 4}, Cube{6, -2, 10, 2}};
  EXPECT_EQ(cubes_of(s), want);
  EXPECT_EQ(expand(s).size(), 8u + 64u);
  EXPECT_EQ(expand(s), expand(want));
}

TEST(OctreeRoundTrip, ColorOctreeKeepsLeavesAndColours) {
  TempDir dir;
  std::mt19937 rng(3);
  std::vector<Index3> v;
  std::vector<std::array<uint8_t, 3>> c;
  std::map<Voxel, std::array<uint8_t, 3>> want;
  // A full 2x2x2 aligned block with eight different colours: a pruning or
  // averaging tree would merge it.
  for (int n = 0; n < 8; ++n) v.push_back({n & 1, (n >> 1) & 1, (n >> 2) & 1});
  for (const Index3& x : random_voxels(rng, 500, {-300, 40, -7}, 30)) v.push_back(x);
  std::uniform_int_distribution<int> byte(0, 255);
  for (const Index3& x : v) {
    c.push_back({uint8_t(byte(rng)), uint8_t(byte(rng)), uint8_t(byte(rng))});
    want[{x.i, x.j, x.k}] = c.back();  // the last colour of a repeated voxel wins
  }
  const std::string path = dir.file("map.ot");
  gio::write_color_octree(path, 0.02, v, c);

  std::unique_ptr<octomap::AbstractOcTree> any(octomap::AbstractOcTree::read(path));
  ASSERT_TRUE(any);
  auto* tree = dynamic_cast<octomap::ColorOcTree*>(any.get());
  ASSERT_TRUE(tree);
  EXPECT_DOUBLE_EQ(tree->getResolution(), 0.02);
  std::map<Voxel, std::array<uint8_t, 3>> got;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    EXPECT_EQ(it.getDepth(), 16u);
    EXPECT_TRUE(tree->isNodeOccupied(*it));
    octomap::OcTreeKey k = it.getKey();
    auto col = it->getColor();
    got[{int32_t(k[0]) - 32768, int32_t(k[1]) - 32768, int32_t(k[2]) - 32768}] = {col.r, col.g, col.b};
  }
  EXPECT_EQ(got, want);

  gio::OctreeReadResult r;
  VoxelSet s = gio::read_octree_file(path, &r);
  EXPECT_EQ(r.id, "ColorOcTree");
  std::set<Voxel> keys;
  for (auto& [x, col] : want) keys.insert(x);
  EXPECT_EQ(expand(s), keys);
}

TEST(OctreeRoundTrip, EmptySetsAndIndexRange) {
  TempDir dir;
  gio::write_color_octree(dir.file("empty.ot"), 0.1, {}, {});
  gio::write_binary_octree(dir.file("empty.bt"), 0.1, {});
  EXPECT_TRUE(gio::read_octree_file(dir.file("empty.ot")).boxes.empty());
  EXPECT_TRUE(gio::read_octree_file(dir.file("empty.bt")).boxes.empty());
  std::unique_ptr<octomap::AbstractOcTree> lib(octomap::AbstractOcTree::read(dir.file("empty.ot")));
  ASSERT_TRUE(lib);

  for (Index3 bad : {Index3{32768, 0, 0}, Index3{0, -32769, 0}}) {
    EXPECT_THROW(gio::write_binary_octree(dir.file("bad.bt"), 0.1, {bad}), std::runtime_error);
    EXPECT_THROW(gio::write_color_octree(dir.file("bad.ot"), 0.1, {bad}, {{{0, 0, 0}}}), std::runtime_error);
  }
  EXPECT_FALSE(fs::exists(dir.file("bad.bt")));
  EXPECT_EQ(dir.entries().size(), 2u);  // no temporaries left behind
}

TEST(OctreeRead, DepthSixteenChainsAreTheLimit) {
  TempDir dir;
  // 15 inner levels below the root: the leaf sits at depth 16, key 0.
  put(dir.file("deep.bt"), bt_chain(15));
  VoxelSet s = gio::read_octree_file(dir.file("deep.bt"));
  EXPECT_EQ(cubes_of(s), (std::vector<Cube>{Cube{-32768, -32768, -32768, 1}}));
  put(dir.file("deep.ot"), ot_chain(17));
  EXPECT_EQ(cubes_of(gio::read_octree_file(dir.file("deep.ot"))),
            (std::vector<Cube>{Cube{-32768, -32768, -32768, 1}}));
}

// ---- hostile files ---------------------------------------------------------

TEST(OctreeHostile, MissingEmptyAndWrongHeader) {
  TempDir dir;
  expect_refused(dir.file("absent.bt"), "No such file");
  expect_refused(dir.path.string(), "not a regular file");
  put(dir.file("empty.bt"), "");
  expect_refused(dir.file("empty.bt"), "empty");
  put(dir.file("text.bt"), "hello world\n");
  expect_refused(dir.file("text.bt"), "not an OctoMap file");
  put(dir.file("legacy.bt"), std::string("\x03\x00\x00\x00", 4) + std::string(12, '\0'));
  expect_refused(dir.file("legacy.bt"), "not an OctoMap file");
  put(dir.file("nodata.bt"), "# Octomap OcTree binary file\nid OcTree\nsize 1\nres 0.1\n");
  expect_refused(dir.file("nodata.bt"), "'data'");
  put(dir.file("id.bt"), bt_chain(2).replace(bt_chain(2).find("id OcTree"), 9, "id FooTree"));
  expect_refused(dir.file("id.bt"), "FooTree");
  put(dir.file("stamped.ot"), ot_header(0, "0.1", "OcTreeStamped"));
  expect_refused(dir.file("stamped.ot"), "OcTreeStamped");
  put(dir.file("keyword.bt"), "# Octomap OcTree binary file\nid OcTree\nfoo 3\nsize 3\nres 0.1\ndata\n" +
                                  std::string("\x02\x00", 2));
  expect_refused(dir.file("keyword.bt"), "foo");
  put(dir.file("twice.bt"), "# Octomap OcTree binary file\nid OcTree\nsize 2\nres 0.1\nres 0.2\ndata\n" +
                                std::string("\x02\x00", 2));
  expect_refused(dir.file("twice.bt"), "two 'res'");
}

TEST(OctreeHostile, BadResolutions) {
  TempDir dir;
  int n = 0;
  for (std::string res : {"0", "-0.1", "nan", "NaN", "inf", "-inf", "1e-320", "1e400", "abc", "0x1p-3",
                          "0.1.2", ""}) {
    std::string p = dir.file("res" + std::to_string(n++) + ".bt");
    put(p, bt_header(2, res) + std::string("\x02\x00", 2));
    expect_refused(p);
    std::string q = dir.file("res" + std::to_string(n++) + ".ot");
    float v = 1;
    put(q, ot_header(1, res) + std::string(reinterpret_cast<const char*>(&v), 4) + '\0');
    expect_refused(q);
  }
}

TEST(OctreeHostile, TooDeep) {
  TempDir dir;
  put(dir.file("deep17.bt"), bt_chain(16));
  expect_refused(dir.file("deep17.bt"), "deeper than 16");
  put(dir.file("deep17.ot"), ot_chain(18));
  expect_refused(dir.file("deep17.ot"), "deeper than 16");
  // Deep enough to overflow liboctomap's recursion.
  put(dir.file("abyss.bt"), bt_chain(1 << 20));
  expect_refused(dir.file("abyss.bt"), "deeper than 16");
  put(dir.file("abyss.ot"), ot_chain(1 << 20));
  expect_refused(dir.file("abyss.ot"), "deeper than 16");
}

TEST(OctreeHostile, SizeMismatchHugeSizeAndTrailingBytes) {
  TempDir dir;
  const std::string data = std::string("\x02\x00", 2);  // root with one occupied leaf: 2 nodes
  put(dir.file("huge.bt"), bt_header(4294967295u) + data);
  expect_refused(dir.file("huge.bt"), "at most");
  put(dir.file("toobig.bt"), "# Octomap OcTree binary file\nid OcTree\nsize 99999999999\nres 0.1\ndata\n" + data);
  expect_refused(dir.file("toobig.bt"), "size");
  put(dir.file("hugeot.ot"), ot_header(4000000000u) + std::string(20, '\0'));
  expect_refused(dir.file("hugeot.ot"), "at most");
  put(dir.file("more.bt"), bt_header(3) + data);
  expect_refused(dir.file("more.bt"));
  put(dir.file("fewer.bt"), bt_header(1) + data);
  expect_refused(dir.file("fewer.bt"));
  put(dir.file("trail.bt"), bt_header(2) + data + "xyz");
  expect_refused(dir.file("trail.bt"), "unexpected bytes");
  put(dir.file("zero.ot"), ot_header(0) + "junk");
  expect_refused(dir.file("zero.ot"), "unexpected bytes");
  put(dir.file("bare.bt"), bt_header(1) + std::string(2, '\0'));
  expect_refused(dir.file("bare.bt"), "bare root");
  float nan = std::nanf("");
  put(dir.file("nan.ot"), ot_header(1) + std::string(reinterpret_cast<const char*>(&nan), 4) + '\0');
  expect_refused(dir.file("nan.ot"), "finite");
}

TEST(OctreeHostile, EveryTruncationIsRefused) {
  TempDir dir;
  std::mt19937 rng(5);
  std::vector<Index3> v = random_voxels(rng, 60, {0, 0, 0}, 12);
  gio::write_binary_octree(dir.file("ok.bt"), 0.1, v);
  gio::write_color_octree(dir.file("ok.ot"), 0.1, v, std::vector<std::array<uint8_t, 3>>(v.size(), {{9, 8, 7}}));
  for (const char* name : {"ok.bt", "ok.ot"}) {
    const std::string whole = get(dir.file(name));
    ASSERT_NO_THROW(gio::read_octree_file(dir.file(name)));
    for (std::size_t cut = 0; cut < whole.size(); ++cut) {
      const std::string p = dir.file("cut_" + std::to_string(cut) + "_" + name);
      put(p, whole.substr(0, cut));
      expect_refused(p);
      fs::remove(p);
    }
  }
}

TEST(OctreeHostile, BitFlipsNeverCrash) {
  TempDir dir;
  std::mt19937 rng(17);
  std::vector<Index3> v = random_voxels(rng, 200, {-5, -5, -5}, 10);
  gio::write_binary_octree(dir.file("ok.bt"), 0.1, v);
  gio::write_color_octree(dir.file("ok.ot"), 0.1, v, std::vector<std::array<uint8_t, 3>>(v.size(), {{1, 2, 3}}));
  int loaded = 0, refused = 0;
  for (const char* name : {"ok.bt", "ok.ot"}) {
    const std::string whole = get(dir.file(name));
    const std::size_t data = whole.find("data\n") + 5;
    const std::string p = dir.file(std::string("flip_") + name);
    for (int trial = 0; trial < 400; ++trial) {
      std::string b = whole;
      int flips = 1 + trial % 3;
      // Mostly the node stream, sometimes the header.
      std::uniform_int_distribution<std::size_t> at(trial % 8 == 0 ? 0 : data, b.size() - 1);
      for (int f = 0; f < flips; ++f) b[at(rng)] ^= char(1u << (rng() % 8));
      put(p, b);
      try {
        gio::OctreeReadResult r;
        VoxelSet s = gio::read_octree_file(p, &r);
        EXPECT_EQ(s.boxes.size(), r.occupied_leaves);
        ++loaded;
      } catch (const std::runtime_error& e) {
        EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
        ++refused;
      }
    }
  }
  EXPECT_GT(refused, 0);
  std::cout << "[ flips   ] " << loaded << " loaded, " << refused << " refused\n";
}

// ---- AtomicFile --------------------------------------------------------------

TEST(AtomicFile, UncommittedLeavesOldFileAndNoTemporary) {
  TempDir dir;
  const std::string p = dir.file("out.txt");
  put(p, "old");
  {
    gio::AtomicFile f(p);
    f.stream() << "new content";
    EXPECT_TRUE(fs::exists(f.temporary()));
    EXPECT_EQ(fs::path(f.temporary()).parent_path(), dir.path);
  }
  EXPECT_EQ(get(p), "old");
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, CommitReplaces) {
  TempDir dir;
  const std::string p = dir.file("out.bin");
  put(p, "old");
  std::string big(300000, 'x');  // more than the stream's buffer
  big[12345] = '\0';
  {
    gio::AtomicFile f(p);
    f.write(big.data(), big.size());
    f.commit();
  }
  EXPECT_EQ(get(p), big);
  gio::write_file_atomically(p, "short");
  EXPECT_EQ(get(p), "short");
  gio::write_file_atomically(dir.file("fresh"), "");
  EXPECT_TRUE(fs::exists(dir.file("fresh")));
  EXPECT_EQ(dir.entries().size(), 2u);
}

TEST(AtomicFile, SignalCleanupAndErrors) {
  TempDir dir;
  const std::string p = dir.file("out.txt");
  {
    gio::AtomicFile a(p), b(p);
    a.stream() << "a";
    EXPECT_NE(a.temporary(), b.temporary());
    gio::remove_pending_temporaries();
    EXPECT_FALSE(fs::exists(a.temporary()));
    EXPECT_FALSE(fs::exists(b.temporary()));
    EXPECT_THROW(a.commit(), std::runtime_error);
  }
  EXPECT_TRUE(dir.entries().empty());
  try {
    gio::write_file_atomically(dir.file("no/such/folder/x"), "x");
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/folder/x"), std::string::npos) << e.what();
  }
  fs::create_directory(dir.file("adir"));
  EXPECT_THROW(gio::write_file_atomically(dir.file("adir"), "x"), std::runtime_error);
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"adir"});
}

// ---- the plugin ----------------------------------------------------------------

TEST(OctomapReaderPlugin, ThroughTheAbi) {
#ifdef GRASPMAP_PLUGIN_DIR
  const std::string so = std::string(GRASPMAP_PLUGIN_DIR) + "/gm_readers_octomap.so";
#else
  const std::string so;
#endif
  if (so.empty() || !fs::exists(so)) GTEST_SKIP() << "plugin " << so << " not built; skipping";
  graspmap::PluginRegistry reg;
  ASSERT_TRUE(reg.load(so)) << (reg.notes().empty() ? "" : reg.notes()[0].message);
  ASSERT_EQ(reg.plugins().size(), 1u);
  const graspmap::LoadedPlugin& reader = reg.plugins()[0];
  EXPECT_EQ(reader.abi_version, GM_ABI_VERSION);
  ASSERT_NE(reader.reader(), nullptr);
  EXPECT_STREQ(reader.name, "octomap");
  EXPECT_STREQ(reader.reader()->extensions, "bt,ot");
  EXPECT_STREQ(reader.reader()->prefixes, "");
  auto read = [&](const std::string& path, const gm_option* opt, size_t n, const gm_voxel_sink* sink, char* err,
                  size_t len) { return graspmap::test::read_with(reader, path.c_str(), opt, n, sink, err, len); };

  struct Host {
    double leaf = 0;
    uint64_t voxels = 0;
    std::map<std::string, std::string> info;
  } host;
  gm_voxel_sink sink;
  sink.host = &host;
  sink.set_resolution = [](void* h, double leaf) { static_cast<Host*>(h)->leaf = leaf; return int(GM_OK); };
  sink.add_box = [](void* h, const int32_t*, const uint32_t* s) {
    static_cast<Host*>(h)->voxels += uint64_t(s[0]) * s[1] * s[2];
    return int(GM_OK);
  };
  sink.set_info = [](void* h, const char* k, const char* v) { static_cast<Host*>(h)->info[k] = v; };

  TempDir dir;
  gio::write_binary_octree(dir.file("a.bt"), 0.25, {{0, 0, 0}, {1, 0, 0}, {-3, 7, 9}});
  char err[512] = "";
  ASSERT_EQ(read(dir.file("a.bt"), nullptr, 0, &sink, err, sizeof err), GM_OK) << err;
  EXPECT_EQ(host.leaf, 0.25);
  EXPECT_EQ(host.voxels, 3u);
  EXPECT_EQ(host.info["format"], "bt");

  gm_option opt = {"threshold", "0.7"};
  EXPECT_EQ(read(dir.file("a.bt"), &opt, 1, &sink, err, sizeof err), GM_ERROR);
  EXPECT_NE(std::string(err).find("threshold"), std::string::npos) << err;
  char tiny[8];
  EXPECT_EQ(read(dir.file("missing.bt"), nullptr, 0, &sink, tiny, sizeof tiny), GM_ERROR);
  EXPECT_EQ(std::strlen(tiny), 7u);
  EXPECT_EQ(read(dir.file("missing.bt"), nullptr, 0, &sink, err, sizeof err), GM_ERROR);
  EXPECT_NE(std::string(err).find("missing.bt"), std::string::npos) << err;
}
