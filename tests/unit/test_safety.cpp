// Hostile inputs and hostile surroundings (nothing crashes, nothing is
// lost): plugin files and folders others may write, the current directory,
// resource guards refusing up front with their estimate, absurd headers,
// interruption during the preparation phase, and identical maps for any
// thread count under repetition.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <stdlib.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "plugin_test_util.hpp"
#include "graspmap/plugin_host.hpp"
#include "graspmap/resource_guard.hpp"
#include "run_cli.hpp"

namespace fs = std::filesystem;
using namespace graspmap;
using nlohmann::json;

namespace {

using graspmap::test::NoPluginPath;

const std::string kExtra = std::string(GRASPMAP_TEST_PLUGIN_DIR) + "/gmtest_good_extra.so";

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

struct Scratch : test::ScratchDir {
  std::string add_extra(const std::string& sub = "") const {
    fs::path dir = sub.empty() ? path : path / sub;
    fs::create_directories(dir);
    fs::permissions(dir, fs::perms(0755));
    fs::copy_file(kExtra, dir / "gmtest_good_extra.so");
    fs::permissions(dir / "gmtest_good_extra.so", fs::perms(0755));
    return (dir / "gmtest_good_extra.so").string();
  }
};

using InDir = graspmap::test::CwdGuard;

using graspmap::test::note_for;

bool loaded(const PluginRegistry& reg, const std::string& name) {
  for (const LoadedPlugin& p : reg.plugins())
    if (name == p.name) return true;
  return false;
}

size_t metric_count(const PluginRegistry& reg) {
  size_t n = 0;
  for (const LoadedPlugin& p : reg.plugins()) n += p.metric() != nullptr;
  return n;
}

// The metrics the build's own plugins register (8 with the wrench metric,
// 7 in a build without Qhull).
size_t builtin_metric_count() {
  PluginRegistry reg;
  reg.discover({});
  return metric_count(reg);
}

}  // namespace

// ---- plugins ---------------------------------------------------------------

TEST(PluginSafety, GroupOrWorldWritablePluginFilesAreRefusedAndTheRestLoads) {
  NoPluginPath env;
  for (unsigned mode : {0775u, 0757u, 0666u, 0620u}) {
    Scratch d;
    const std::string so = d.add_extra();
    fs::permissions(so, fs::perms(mode));
    PluginRegistry reg;
    reg.discover({d.str()});
    const PluginNote* n = note_for(reg, so);
    ASSERT_NE(n, nullptr) << std::oct << mode;
    EXPECT_TRUE(has(n->message, "refused")) << n->message;
    EXPECT_TRUE(has(n->message, (mode & 02) ? "world-writable" : "group-writable")) << n->message;
    char m[8];
    std::snprintf(m, sizeof m, "%04o", mode);
    EXPECT_TRUE(has(n->message, m)) << n->message;
    EXPECT_FALSE(loaded(reg, "test-extra"));
    EXPECT_EQ(metric_count(reg), builtin_metric_count()) << "the built-ins still load";
  }
  Scratch ok;  // the same file, writable by its owner only, loads
  ok.add_extra();
  PluginRegistry reg;
  reg.discover({ok.str()});
  EXPECT_TRUE(loaded(reg, "test-extra"));
  EXPECT_TRUE(reg.notes().empty());
}

TEST(PluginSafety, GroupOrWorldWritableFoldersAreRefusedWithTheirPath) {
  NoPluginPath env;
  for (unsigned mode : {0777u, 01777u, 0770u}) {
    Scratch d;
    d.add_extra("plugins");
    const std::string dir = d.str() + "/plugins";
    fs::permissions(dir, fs::perms(mode));
    PluginRegistry reg;
    reg.discover({dir});
    const PluginNote* n = note_for(reg, dir);
    ASSERT_NE(n, nullptr) << std::oct << mode;
    EXPECT_TRUE(has(n->message, "refused plugin folder")) << n->message;
    EXPECT_TRUE(has(n->message, (mode & 02) ? "world-writable" : "group-writable")) << n->message;
    EXPECT_FALSE(loaded(reg, "test-extra"));
    EXPECT_EQ(metric_count(reg), builtin_metric_count());
  }
}

TEST(PluginSafety, TheCurrentDirectoryIsNeverSearchedButARelativePluginDirIs) {
  NoPluginPath env;
  Scratch d;
  d.add_extra();
  d.add_extra("rel");
  InDir in(d.path);
  {
    PluginRegistry reg;
    reg.discover({});
    EXPECT_FALSE(loaded(reg, "test-extra")) << "a plugin in the current directory was loaded";
    EXPECT_EQ(reg.searched(), std::vector<std::string>{default_plugin_dir()});
  }
  {
    PluginRegistry reg;  // named explicitly, a relative folder is fine
    reg.discover({"rel"});
    EXPECT_TRUE(loaded(reg, "test-extra"));
    EXPECT_TRUE(reg.notes().empty());
  }
  {
    PluginRegistry reg;  // and so is "." when it is named
    reg.discover({"."});
    EXPECT_TRUE(loaded(reg, "test-extra"));
  }
  // The command, run from that folder: nothing implicit, the relative
  // --plugin-dir honoured.
  const std::string cd = "cd " + test::quote(d.str()) + " && env -u GRASPMAP_PLUGIN_PATH";
  auto plain = test::run_cli({"plugins"}, cd);
  EXPECT_EQ(plain.status, 0) << plain.err;
  EXPECT_FALSE(has(plain.out, "test-extra")) << plain.out;
  auto rel = test::run_cli({"plugins", "--plugin-dir", "rel"}, cd);
  EXPECT_EQ(rel.status, 0) << rel.err;
  EXPECT_TRUE(has(rel.out, "test-extra")) << rel.out;
}

TEST(PluginSafety, TheCommandWarnsAboutAWritableFolderAndGoesOn) {
  Scratch d;
  d.add_extra("open");
  fs::permissions(d.path / "open", fs::perms(0777));
  auto r = test::run_cli({"plugins", "--plugin-dir", d.str() + "/open"}, "env -u GRASPMAP_PLUGIN_PATH");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(has(r.out, d.str() + "/open")) << r.out;  // the listing shows refusals
  EXPECT_TRUE(has(r.out, "world-writable")) << r.out;
  EXPECT_FALSE(has(r.out, "test-extra")) << r.out;
  EXPECT_TRUE(has(r.out, "superimposition+coplanarity")) << r.out;
  auto plan = test::run_cli({"plan", "--leaf", "0.04", "--gripper", "simple", "--plugin-dir", d.str() + "/open",
                             "--out", d.str() + "/out"},
                            "env -u GRASPMAP_PLUGIN_PATH");
  EXPECT_EQ(plan.status, 0) << plan.err;
  EXPECT_TRUE(has(plan.err, "world-writable")) << plan.err;
}

// ---- resource guards ---------------------------------------------------------

TEST(ResourceGuard, DiskSpaceRefusalStatesTheEstimate) {
  EXPECT_EQ(disk_space_error(100, 100, "out"), "");
  std::string why = disk_space_error(uint64_t(3) << 30, uint64_t(5) << 20, "runs/x");
  EXPECT_TRUE(has(why, "3.00 GiB")) << why;
  EXPECT_TRUE(has(why, "5.0 MiB")) << why;
  EXPECT_TRUE(has(why, "'runs/x'")) << why;
  EXPECT_GT(free_disk_bytes("/tmp"), 0u);
  // A folder that does not exist yet: its nearest parent's disk.
  EXPECT_EQ(free_disk_bytes("/tmp/graspmap-no-such/a/b") > 0, true);
  EXPECT_GT(free_disk_bytes("no-such-relative-folder/x"), 0u);
}

TEST(ResourceGuard, EstimatesSaturateAndHugeSweepsAreRefusedUpFront) {
  const uint64_t max = std::numeric_limits<uint64_t>::max();
  EXPECT_EQ(sweep_memory_bytes(max / 2, 3), max);
  EXPECT_EQ(output_bytes_estimate(max / 4, 255, 10), max);
  try {
    guard_plan_resources(uint64_t(1) << 50, uint64_t(1) << 48, 4, 10, 1, "/tmp");
    ADD_FAILURE() << "2^50 candidates were not refused";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(has(e.what(), "scoring 1125899906842624 candidates")) << e.what();
    EXPECT_TRUE(has(e.what(), "needs")) << e.what();
  }
  try {  // memory fits, the disk does not
    guard_plan_resources(1000, uint64_t(1) << 45, 4, 10, 1, "/tmp");
    ADD_FAILURE() << "2^45 map voxels of output were not refused";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(has(e.what(), "the outputs need about")) << e.what();
  }
  EXPECT_NO_THROW(guard_plan_resources(1000, 250, 4, 10, 3, "/tmp"));
}

TEST(ResourceGuard, OutputEstimateCoversWhatAPlanWrites) {
  Scratch d;
  auto r = test::run_cli({"plan", "--leaf", "0.02", "--gripper", "simple", "--rolls", "6", "--top", "20",
                          "--out", d.str(), "--quiet"});
  ASSERT_EQ(r.status, 0) << r.err;
  json g = json::parse(test::slurp(d.str() + "/grasps.json"));
  const uint64_t voxels = g["target"]["surface_voxels"].get<uint64_t>();
  uint64_t written = 0;
  for (const char* f : {"grasps.json", "map.ply", "map.ot"}) written += fs::file_size(d.path / f);
  const uint64_t est = output_bytes_estimate(voxels, 6, 20);
  EXPECT_GE(est, written);
  EXPECT_LT(est, 3 * written + (1u << 16)) << "the estimate should stay close";
}

TEST(ResourceGuard, PlanOntoAFullDiskIsRefusedBeforeScoring) {
  Scratch d;
  const std::string tiny = d.str() + "/tiny";
  fs::create_directories(tiny);
  if (::mount("tmpfs", tiny.c_str(), "tmpfs", 0, "size=64k") != 0)
    GTEST_SKIP() << "cannot mount a small tmpfs here (needs root): " << std::strerror(errno);
  std::ofstream(tiny + "/grasps.json") << "old";
  const auto t0 = std::chrono::steady_clock::now();
  auto r = test::run_cli({"plan", "--leaf", "0.01", "--out", tiny + "/run"});
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  auto r2 = test::run_cli({"plan", "--leaf", "0.01", "--out", tiny});
  const std::string old = test::slurp(tiny + "/grasps.json");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(tiny)) left.push_back(e.path().filename().string());
  ::umount(tiny.c_str());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(has(r.err, "the outputs need about")) << r.err;
  EXPECT_TRUE(has(r.err, "is free on the disk of output folder")) << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  EXPECT_FALSE(has(r.out, "scored")) << "refused after scoring";
  EXPECT_LT(s, 20.0);
  EXPECT_EQ(r2.status, 1) << r2.err;
  EXPECT_EQ(old, "old");
  EXPECT_EQ(left, std::vector<std::string>{"grasps.json"});
}

TEST(ResourceGuard, AbsurdSizesAreRefusedBeforeAllocating) {
  Scratch d;
  // A header claiming 2^32-1 nodes over a few bytes.
  std::ofstream(d.str() + "/huge.bt", std::ios::binary)
      << "# Octomap OcTree binary file\nid OcTree\nsize 4294967295\nres 0.01\ndata\n" << std::string(16, '\xff');
  // A valid tree of two voxels 65535 apart: a dense grid of 2^48 voxels.
  {
    octomap::OcTree t(0.01);
    t.updateNode(octomap::OcTreeKey(0, 0, 0), true, true);
    t.updateNode(octomap::OcTreeKey(65535, 65535, 65535), true, true);
    t.updateInnerOccupancy();
    ASSERT_TRUE(t.writeBinary(d.str() + "/far.bt"));
  }
  struct Case {
    std::vector<std::string> args;
    const char* needle;
  };
  const std::vector<Case> cases = {
      {{"plan", "--target", d.str() + "/huge.bt"}, "claims 4294967295 nodes"},
      {{"plan", "--target", d.str() + "/far.bt", "--gripper", "simple"}, "needs"},
      {{"info", d.str() + "/far.bt"}, "needs"},
      {{"plan", "--target", "builtin:box:1000x1000x1000"}, "builtin"},
      {{"plan", "--target", "builtin:sphere:1e300"}, "builtin"},
      {{"plan", "--leaf", "1e-9"}, "leaf"},
      {{"plan", "--leaf", "1e-300"}, "leaf"},
  };
  for (const Case& c : cases) {
    std::string joined;
    for (const auto& a : c.args) joined += a + " ";
    const auto t0 = std::chrono::steady_clock::now();
    auto r = test::run_cli([&] {
      auto a = c.args;
      a.insert(a.end(), {"--out", d.str() + "/out"});
      if (a[0] == "info") a.resize(a.size() - 2);
      return a;
    }());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    EXPECT_EQ(r.status, 1) << joined << "\n" << r.err;
    EXPECT_TRUE(has(r.err, c.needle)) << joined << "\n" << r.err;
    EXPECT_EQ(test::count_lines(r.err), 1u) << joined << "\n" << r.err;
    EXPECT_LT(s, 10.0) << joined << ": refused only after " << s << " s";
  }
  EXPECT_FALSE(fs::exists(d.path / "out" / "map.ply"));
}

// ---- interruption ------------------------------------------------------------

namespace {

// Runs a plan in the background and signals it `after` seconds in (a second
// signal `again` seconds later when > 0); returns its status and the seconds
// it took from the first signal to its exit.
struct Interrupted {
  int status = -1;
  double after_signal = 0;
  std::string err;
};

Interrupted interrupt_plan(const std::vector<std::string>& args, const char* sig, double after, double again = 0) {
  std::string cmd = test::quote(GRASPMAP_EXE);
  for (const auto& a : args) cmd += " " + test::quote(a);
  const std::string base = "/tmp/graspmap_int_" + std::to_string(getpid());
  // The shell reports how long the process lived after the signal.
  std::string sh = cmd + " >/dev/null 2>" + base + ".err </dev/null & p=$!; sleep " + std::to_string(after) + "; kill -" + sig +
                   " $p; t0=$(date +%s.%N); " +
                   (again > 0 ? "sleep " + std::to_string(again) + "; kill -" + sig + " $p 2>/dev/null; " : "") +
                   "wait $p; rc=$?; t1=$(date +%s.%N); echo \"$rc $t0 $t1\" >" + base + ".rc";
  std::system(("sh -c " + test::quote(sh)).c_str());
  Interrupted r;
  std::istringstream in(test::slurp(base + ".rc"));
  double t0 = 0, t1 = 0;
  in >> r.status >> t0 >> t1;
  r.after_signal = t1 - t0;
  r.err = test::slurp(base + ".err");
  std::remove((base + ".rc").c_str());
  std::remove((base + ".err").c_str());
  return r;
}

std::vector<std::string> listing(const fs::path& d) {
  std::vector<std::string> v;
  for (const auto& e : fs::directory_iterator(d)) v.push_back(e.path().filename().string());
  std::sort(v.begin(), v.end());
  return v;
}

}  // namespace

TEST(Interrupt, DuringThePreparationStopsPromptlyAndWritesNothing) {
  // Leaf 2.5 mm: reading and preparing the satellite take several seconds,
  // most of them in the normal estimation; the signal lands in that phase.
  for (const char* sig : {"INT", "TERM"}) {
    Scratch d;
    std::ofstream(d.str() + "/grasps.json") << "old";
    auto r = interrupt_plan({"plan", "--leaf", "0.0025", "--threads", "2", "--out", d.str()}, sig, 2.0);
    EXPECT_EQ(r.status, 3) << sig << ": " << r.err;
    EXPECT_TRUE(has(r.err, "interrupted")) << r.err;
    // "Promptly": a loose bound (the machines are shared and ASan is slow),
    // still well below what the whole preparation at this leaf takes.
    EXPECT_LT(r.after_signal, 10.0) << sig << ": took " << r.after_signal << " s to stop";
    std::printf("SIGNAL %s: exit %d, %.3f s after the signal\n", sig, r.status, r.after_signal);
    EXPECT_EQ(test::slurp(d.str() + "/grasps.json"), "old");
    EXPECT_EQ(listing(d.path), std::vector<std::string>{"grasps.json"}) << "temporaries or outputs left";
  }
}

TEST(Interrupt, ASecondSignalStopsAtOnceEvenWhileReading) {
  Scratch d;
  auto r = interrupt_plan({"plan", "--leaf", "0.0025", "--threads", "2", "--out", d.str(), "--quiet"}, "INT", 0.2,
                          0.2);
  EXPECT_EQ(r.status, 3) << r.err;
  EXPECT_TRUE(has(r.err, "interrupted")) << r.err;
  EXPECT_LT(r.after_signal, 10.0) << "took " << r.after_signal << " s";
  std::printf("second SIGINT: exit %d, %.3f s after the first\n", r.status, r.after_signal);
  EXPECT_TRUE(listing(d.path).empty());
}

// ---- determinism under load ---------------------------------------------------

TEST(Determinism, IdenticalMapsForOneTwoAndEightThreadsRepeated) {
  Scratch d;
  // More threads than cores (8 on CI's 2) is the loaded case: dynamic
  // scheduling hands voxels out in a different order every run.
  const std::vector<std::string> threads = {"1", "2", "8", "8"};
  for (size_t i = 0; i < threads.size(); ++i) {
    auto r = test::run_cli({"plan", "--target", "builtin:satellite", "--leaf", "0.02", "--gripper", "simple",
                            "--metric", "1,7", "--threads", threads[i], "--out", d.str() + "/r" + std::to_string(i),
                            "--quiet"});
    ASSERT_EQ(r.status, 0) << r.err;
  }
  auto strip = [](json j) {
    j.erase("engine");
    j.erase("run");
    j.erase("seconds");
    return j;
  };
  for (const char* metric : {"superimposition", "superimposition+coplanarity"}) {
    const std::string ref = d.str() + "/r0/" + metric;
    const std::string ply = test::slurp(ref + "/map.ply"), ot = test::slurp(ref + "/map.ot");
    const json g = strip(json::parse(test::slurp(ref + "/grasps.json")));
    ASSERT_GT(ply.size(), 1000u);
    EXPECT_FALSE(g["grasps"].empty());
    for (size_t i = 1; i < threads.size(); ++i) {
      const std::string run = d.str() + "/r" + std::to_string(i) + "/" + metric;
      SCOPED_TRACE(std::string(metric) + ", run " + std::to_string(i) + " on " + threads[i] + " threads");
      EXPECT_EQ(test::slurp(run + "/map.ply"), ply);
      EXPECT_EQ(test::slurp(run + "/map.ot"), ot);
      json o = json::parse(test::slurp(run + "/grasps.json"));
      EXPECT_EQ(o["engine"]["threads"].get<int>(), std::stoi(threads[i]));
      EXPECT_EQ(strip(o), g);
    }
  }
}
