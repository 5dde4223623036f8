// Hostile numbers: values that must not reach the core
// unchecked, and exit statuses as outputs.md gives them. Each case runs the
// command as a user would and checks the status, that stderr is one line,
// and that nothing was written.
// GCC 12 at -O1 (the sanitizer build) reports -Wmaybe-uninitialized inside
// std::regex's automaton, a known false positive of that compiler; it is
// reported at lines of <functional>, which gtest.h includes first, hence
// before every include.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <gtest/gtest.h>
#include <omp.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "graspmap/core/gripper.hpp"
#include "graspmap/core/parallel_error.hpp"
#include "graspmap/pose.hpp"
#include "graspmap/probes.hpp"
#include <nlohmann/json.hpp>

#include "run_cli.hpp"

namespace fs = std::filesystem;
using namespace graspmap;

namespace {

const std::string kBox = "builtin:box:0.2x0.1x0.06";

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

using Scratch = test::ScratchDir;

// Exit `status`, one line on stderr holding every part, nothing in `out`.
void expect_refusal(const std::vector<std::string>& args, int status, const std::vector<std::string>& parts,
                    const std::string& out = "", const std::string& env = "") {
  std::string shown;
  for (const std::string& a : args) shown += a + " ";
  const test::CliResult r = test::run_cli(args, env);
  EXPECT_EQ(r.status, status) << shown << "\n" << r.err;
  if (status == 1) {
    EXPECT_EQ(test::count_lines(r.err), 1u) << shown << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("graspmap: error: ", 0), 0u) << shown << "\n" << r.err;
  }
  for (const std::string& p : parts) {
    EXPECT_TRUE(has(r.err, p)) << shown << "\nwanted '" << p << "' in\n" << r.err;
  }
  if (!out.empty()) {
    EXPECT_FALSE(fs::exists(out) && !fs::is_empty(out)) << shown << ": something was written";
  }
}

// A '-0' written as a number ("-0", "-0.0", "-0e0"), not "-0.5".
bool is_negative_zero_text(const std::string& t) {
  static const std::regex re(R"(\s*-0(\.0*)?([eE][-+]?[0-9]+)?\s*)");
  return std::regex_match(t, re);
}

// The grasps' scores in grasps.json, as read back (a "-0.0" reads as -0.0).
std::vector<double> json_scores(const std::string& text) {
  std::vector<double> out;
  const nlohmann::json doc = nlohmann::json::parse(text);
  for (const auto& g : doc.at("grasps")) out.push_back(g.at("score").get<double>());
  return out;
}

// The `score` column of grasps.csv.
std::vector<std::string> csv_scores(const std::string& c) {
  std::istringstream in(c);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> out;
  size_t col = 0;
  {
    std::istringstream h(line);
    std::string f;
    for (size_t i = 0; std::getline(h, f, ','); ++i)
      if (f == "score") col = i;
  }
  while (std::getline(in, line)) {
    std::istringstream r(line);
    std::string f;
    for (size_t i = 0; std::getline(r, f, ','); ++i)
      if (i == col) out.push_back(f);
  }
  return out;
}

// Every vertex property whose name starts with "score" in a binary
// little-endian map.ply: how many are -0.0 (and how many were read).
std::pair<size_t, size_t> negative_zero_scores(const std::string& path) {
  const std::string d = test::slurp(path);
  const size_t end = d.find("end_header\n") + std::strlen("end_header\n");
  std::istringstream hdr(d.substr(0, end));
  std::string line;
  size_t n = 0;
  struct Prop {
    std::string type, name;
  };
  std::vector<Prop> props;
  while (std::getline(hdr, line)) {
    std::istringstream ls(line);
    std::string w, a, b;
    ls >> w >> a >> b;
    if (w == "element" && a == "vertex") n = std::stoul(b);
    if (w == "property") props.push_back({a, b});
  }
  auto size_of = [](const std::string& t) -> size_t {
    if (t == "double") return 8;
    if (t == "float" || t == "int" || t == "uint") return 4;
    if (t == "short" || t == "ushort") return 2;
    return 1;
  };
  size_t stride = 0;
  for (const Prop& p : props) stride += size_of(p.type);
  size_t neg = 0, read = 0;
  for (size_t v = 0; v < n; ++v) {
    size_t at = end + v * stride;
    for (const Prop& p : props) {
      if (p.type == "double" && p.name.rfind("score", 0) == 0) {
        double x;
        std::memcpy(&x, d.data() + at, 8);
        ++read;
        neg += x == 0 && std::signbit(x);
      }
      at += size_of(p.type);
    }
  }
  return {neg, read};
}

}  // namespace

// ---- item 4: numbers that must not reach the core unchecked ----

TEST(HostileNumbers, LocalAtRefusesNonFinitePoints) {
  Scratch s;
  for (const char* x : {"nan", "inf", "-inf"})
    expect_refusal({"local", "--target", kBox, "--leaf", "0.01", "--at", x, "0", "0", "--quiet", "--out", s.str()}, 1,
                   {"local: --at", "is not a finite point"}, s.str());
}

TEST(HostileNumbers, LocalAtRefusesPointsOutsideTheGrid) {
  Scratch s;
  for (const std::vector<std::string>& at :
       {std::vector<std::string>{"1e30", "0", "0"}, {"0", "-1e30", "0"}, {"0", "0", "5"}, {"-3e9", "0", "0"}})
    expect_refusal({"local", "--target", kBox, "--leaf", "0.01", "--at", at[0], at[1], at[2], "--quiet", "--out",
                    s.str()},
                   1, {"local: --at", "lies outside the target's grid [", "] m", "give a point on or near the target"},
                   s.str());
  // A point in the grid but off the surface still names the nearest voxel.
  expect_refusal({"local", "--target", kBox, "--leaf", "0.01", "--at", "0.005", "0.005", "0.005", "--quiet", "--out",
                  s.str()},
                 1, {"nearest surface voxel"}, s.str());
}

TEST(HostileNumbers, NanIsNotAnAbsentLeafScaleOrRadius) {
  Scratch s;
  const std::string out = s.str() + "/out";
  for (const char* v : {"nan", "inf", "-0.01", "0"}) {
    expect_refusal({"plan", "--target", kBox, "--leaf", v, "--out", out}, 1, {"--leaf", "out of range"}, out);
    expect_refusal({"local", "--target", kBox, "--leaf", v, "--at", "0", "0", "0", "--out", out}, 1, {"--leaf"}, out);
    expect_refusal({"info", kBox, "--leaf", v}, 1, {"--leaf"});
    expect_refusal({"voxelize", kBox, "--leaf", v, "-o", out + ".bt"}, 1, {"--leaf"}, out + ".bt");
    expect_refusal({"depthmap", "--target", kBox, "--leaf", v, "--out", out}, 1, {"--leaf"}, out);
  }
  expect_refusal({"plan", "--target", kBox, "--leaf", "0.01", "--nms-radius", "nan", "--out", out}, 1,
                 {"--nms-radius nan is out of range"}, out);
  expect_refusal({"plan", "--target", kBox, "--scale", "nan", "--out", out}, 1, {"--scale nan is out of range"}, out);
  expect_refusal({"plan", "--target", kBox, "--standoff", "inf", "--out", out}, 1, {"--standoff inf"}, out);
}

TEST(HostileNumbers, HugeGripperBoxesGiveNoWrappedGrid) {
  Scratch s;
  const std::string g = s.write("huge.json", R"({"name": "huge",
    "region": {"width": 0.08, "depth": 0.04, "thickness": 0.02},
    "body": [{"min": [-3e7, -3e7, -3e7], "max": [3e7, 0, 3e7]}]})");
  const test::CliResult r =
      test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--gripper", g, "--out", s.str() + "/o"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
  // The probe counts are bounded first (a box this long holds too many centres).
  EXPECT_TRUE(has(r.err, "4294967295")) << r.err;
  EXPECT_FALSE(std::regex_search(r.err, std::regex(R"(-[0-9]{6,})"))) << "a wrapped count: " << r.err;
  // `info` scores nothing: the grid's margin itself is refused, in double.
  const test::CliResult i = test::run_cli({"info", kBox, "--leaf", "0.01", "--gripper", g});
  EXPECT_EQ(i.status, 1) << i.err;
  EXPECT_EQ(test::count_lines(i.err), 1u) << i.err;
  EXPECT_TRUE(has(i.err, "32-bit voxel index range")) << i.err;
  EXPECT_FALSE(std::regex_search(i.err + i.out, std::regex(R"(-[0-9]{6,})"))) << i.err << i.out;
}

TEST(HostileNumbers, ProbeCountsBeyond32BitsAreRefusedUpFront) {
  Scratch s;
  // 40 m boxes at 1 cm: 6.4e10 centres in the body, 8e10 in the region.
  const std::string body = s.write("body.json", R"({"name": "bigbody",
    "region": {"width": 0.08, "depth": 0.04, "thickness": 0.02},
    "body": [{"min": [-20, -40, -20], "max": [20, 0, 20]}]})");
  expect_refusal({"plan", "--target", kBox, "--leaf", "0.01", "--gripper", body, "--metric", "1", "--out",
                  s.str() + "/o"},
                 1, {"collisions", "4294967295", "use a leaf of at least"}, s.str() + "/o");
  const std::string region = s.write("region.json", R"({"name": "bigregion",
    "region": {"width": 100, "depth": 40, "thickness": 20}, "body": []})");
  expect_refusal({"plan", "--target", kBox, "--leaf", "0.01", "--gripper", region, "--metric", "1", "--out",
                  s.str() + "/o"},
                 1, {"region_total", "4294967295"}, s.str() + "/o");
}

TEST(HostileNumbers, ProbeCountBoundHoldsAndSpareTheUsualRuns) {
  // The presets at their default leaves, and finer, pass.
  for (const std::string& name : gripper_preset_names())
    for (double h : {0.01, 0.002, 0.0005}) EXPECT_NO_THROW(check_probe_counts(gripper_preset(name, h), h, ~0u));
  // The bound holds every centre of a posed box (a brute-force count).
  const double h = 0.01;
  const Box b{{-0.043, -0.011, -0.0093}, {0.041, 0.0377, 0.0101}};
  const double bound = max_centres_in_box(b, h, 1e-6 * h);
  for (int pose = 0; pose < 16; ++pose) {
    const Vec3 n = normalized(Vec3{std::cos(pose * 0.7), std::sin(pose * 1.3), 0.3 + 0.1 * pose});
    const Frame f = candidate_frame(Vec3{0.0123 * pose, -0.007 * pose, 0.001}, n, 0, uint32_t(pose % 5), 5);
    uint64_t count = 0;
    for (int k = -20; k <= 20; ++k)
      for (int j = -20; j <= 20; ++j)
        for (int i = -20; i <= 20; ++i)
          count += box_contains(b, f, 1e-6 * h, voxel_centre(i, h), voxel_centre(j, h), voxel_centre(k, h));
    EXPECT_LE(double(count), bound) << "pose " << pose;
  }
  // And a box too large at this leaf is refused with the limit.
  Gripper g = gripper_preset("simple", h);
  g.body.push_back({{-20, -40, -20}, {20, 0, 20}});
  try {
    check_probe_counts(g, h, GM_NEEDS_BODY);
    ADD_FAILURE() << "not refused";
  } catch (const std::runtime_error& e) {
    EXPECT_TRUE(has(e.what(), "4294967295")) << e.what();
  }
}

TEST(HostileNumbers, MetricScoresOutsideTheUnitIntervalAreRefused) {
  Scratch s;
  const std::string dir = GRASPMAP_TEST_SCORE_PLUGIN_DIR;
  for (const std::string& m : {std::string("test-nan-score"), std::string("test-high-score")}) {
    const std::string value = m == "test-nan-score" ? "nan" : "1.5";
    for (const char* threads : {"1", "2"}) {
      const std::string out = s.str() + "/" + m;
      const test::CliResult r = test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--plugin-dir", dir,
                                               "--metric", m, "--threads", threads, "--quiet", "--out", out});
      EXPECT_EQ(r.status, 1) << r.err;
      EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
      const std::regex line("graspmap: error: metric '" + m + "' returned " + value +
                            " for candidate voxel \\(-?[0-9]+, -?[0-9]+, -?[0-9]+\\) roll [0-9]+ of 4; "
                            "scores must lie in \\[0, 1\\].*gmtest_score_.*\\.so\n");
      EXPECT_TRUE(std::regex_match(r.err, line)) << r.err;
      EXPECT_FALSE(fs::exists(out + "/grasps.json")) << "written";
      EXPECT_FALSE(fs::exists(out + "/map.ply")) << "written";
      // The lowest failing candidate, whatever the thread count.
      static std::string first;
      if (std::string(threads) == "1") first = r.err;
      else EXPECT_EQ(r.err, first);
    }
    // local too, and next to a good metric.
    expect_refusal({"local", "--target", kBox, "--leaf", "0.01", "--plugin-dir", dir, "--metric", "1," + m, "--at",
                    "0.005", "0.005", "0.025", "--quiet", "--out", s.str() + "/l"},
                   1, {"metric '" + m + "' returned " + value}, s.str() + "/l");
  }
}

TEST(HostileNumbers, AFailedAllocationInTheTemplateBuildExitsOne) {
  Scratch s;
  for (const char* threads : {"1", "2"}) {
    const test::CliResult r =
        test::run_cli({"plan", "--target", "builtin:satellite", "--leaf", "0.02", "--gripper", "simple", "--threads",
                       threads, "--quiet", "--out", s.str() + "/o"},
                      "GRASPMAP_TEST_FAULT=span-template-build");
    EXPECT_EQ(r.status, 1) << r.err;  // not std::terminate's abort
    EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
    EXPECT_TRUE(has(r.err, "graspmap: error: out of memory")) << r.err;
    EXPECT_TRUE(has(r.err, "--max-memory")) << r.err;
    EXPECT_FALSE(fs::exists(s.str() + "/o/grasps.json"));
  }
  // Off by default: the same run succeeds.
  const test::CliResult ok = test::run_cli({"plan", "--target", "builtin:satellite", "--leaf", "0.02", "--gripper",
                                            "simple", "--quiet", "--formats", "json", "--out", s.str() + "/o"});
  EXPECT_EQ(ok.status, 0) << ok.err;
}

TEST(HostileNumbers, ParallelErrorKeepsTheLowestFailure) {
  for (int threads : {1, 2, 4}) {
    ParallelError e;
    std::vector<int> ran(1000, 0);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 7)
    for (int64_t i = 0; i < 1000; ++i) {
      if (e.skips(i)) continue;
      e.run(i, [&] {
        ran[size_t(i)] = 1;
        if (i == 123 || i == 456 || i == 789) throw std::runtime_error("item " + std::to_string(i));
      });
    }
    ASSERT_TRUE(e.failed());
    for (int i = 0; i <= 123; ++i) EXPECT_EQ(ran[size_t(i)], 1) << i;  // nothing before the failure skipped
    try {
      e.rethrow();
      ADD_FAILURE() << "no rethrow";
    } catch (const std::runtime_error& x) {
      EXPECT_STREQ(x.what(), "item 123");
    }
  }
}

TEST(HostileNumbers, NoNegativeZeroInAnyOutput) {
  Scratch s;
  // M4 on the box: a negative ray sum times a collision factor of 0 gave
  // -0.0 (map.ply's scores, every roll's score in local's grasps.json). The
  // scores only: a frame's axis component may be -0.0, the exact value.
  const std::string out = s.str() + "/plan";
  const test::CliResult r = test::run_cli({"plan", "--target", kBox, "--leaf", "0.01", "--metric", "4,6", "--quiet",
                                           "--formats", "ply,json,csv", "--out", out});
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* m : {"antipodal", "superimposition+antipodal"}) {
    const std::string dir = out + "/" + m;
    const auto [neg, read] = negative_zero_scores(dir + "/map.ply");
    EXPECT_GT(read, 0u) << dir;
    EXPECT_EQ(neg, 0u) << dir << ": -0.0 scores in map.ply";
    for (double v : json_scores(test::slurp(dir + "/grasps.json")))
      EXPECT_FALSE(v == 0 && std::signbit(v)) << dir << "/grasps.json";
    for (const std::string& v : csv_scores(test::slurp(dir + "/grasps.csv")))
      EXPECT_FALSE(is_negative_zero_text(v)) << dir << "/grasps.csv: " << v;
  }
  const std::string lo = s.str() + "/local";
  const test::CliResult l = test::run_cli({"local", "--target", kBox, "--leaf", "0.01", "--metric", "4", "--rolls",
                                           "8", "--at", "0.005", "0.005", "0.025", "--quiet", "--out", lo});
  ASSERT_EQ(l.status, 0) << l.err;
  const std::string j = test::slurp(lo + "/grasps.json");
  const std::vector<double> scores = json_scores(j);
  EXPECT_EQ(scores.size(), 8u) << j;
  EXPECT_TRUE(has(j, "\"score\": 0.0")) << j;  // the rolls that were -0.0
  for (double v : scores) EXPECT_FALSE(v == 0 && std::signbit(v)) << j;
  EXPECT_FALSE(has(j, "\"score\": -0")) << j;
  EXPECT_TRUE(is_negative_zero_text("-0.0") && is_negative_zero_text("-0") && is_negative_zero_text(" -0e0"));
  EXPECT_FALSE(is_negative_zero_text("-0.5") || is_negative_zero_text("0.0") || is_negative_zero_text("-0.0001"));
}

// ---- item 5: exit statuses as outputs.md gives them ----

TEST(HostileNumbers, ValuesOutOfRangeExitOneWithOneLine) {
  Scratch s;
  const std::string out = s.str() + "/o";
  struct Case {
    std::vector<std::string> args;
    std::string part;
  };
  const std::vector<Case> cases = {
      {{"plan", "--max-memory", "0"}, "--max-memory '0' is out of range"},
      {{"plan", "--max-memory", "0G"}, "--max-memory '0G' is out of range"},
      {{"plan", "--max-memory", "99999999T"}, "--max-memory"},
      {{"info", kBox, "--max-memory", "0"}, "--max-memory"},
      {{"plan", "--backend", "bogus"}, "--backend 'bogus' is not one of cpu, reference, cuda or mpi"},
      {{"local", "--backend", "bogus", "--at", "0", "0", "0"}, "--backend 'bogus'"},
      {{"plan", "--layout", "bogus"}, "--layout 'bogus' is not one of auto, dense or sparse"},
      {{"info", kBox, "--layout", "octree"}, "--layout 'octree'"},
      {{"plan", "--rolls", "0"}, "--rolls 0 is out of range"},
      {{"plan", "--rolls", "256"}, "--rolls 256"},
      {{"plan", "--rolls", "-1"}, "--rolls -1"},
      {{"plan", "--rolls", "2.5"}, "--rolls 2.5"},
      {{"plan", "--rolls", "99999999999999999999"}, "--rolls 99999999999999999999"},
      {{"plan", "--threads", "-1"}, "--threads -1 is out of range"},
      {{"plan", "--top", "-3"}, "--top -3 is out of range"},
      {{"plan", "--top", "0"}, "--top 0"},
      {{"plan", "--normal-radius", "9"}, "--normal-radius 9"},
      {{"plan", "--voxels", "0"}, "--voxels 0"},
      {{"info", kBox, "--rolls", "0"}, "--rolls 0"},
      {{"depthmap", "--fx", "nan"}, "--fx nan"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> a = c.args;
    a.insert(a.end(), {"--out", out});
    if (a[0] == "info") a.resize(a.size() - 2);
    expect_refusal(a, 1, {c.part}, out);
  }
}

TEST(HostileNumbers, MalformedCommandLinesStillExitTwo) {
  Scratch s;
  const std::string out = s.str() + "/o";
  for (const std::vector<std::string>& a : std::vector<std::vector<std::string>>{
           {"plan", "--bogus"},
           {"plan", "--rolls"},
           {"plan", "--rolls", "abc"},
           {"plan", "--max-memory", "lots"},
           {"plan", "--leaf", "small"},
           {"local", "--at", "0", "0"},
           // A malformed line wins over a value out of range.
           {"plan", "--backend", "bogus", "--no-such-flag"},
           {"plan", "--rolls", "0", "--top"},
       }) {
    std::vector<std::string> args = a;
    args.insert(args.end(), {"--out", out});
    expect_refusal(args, 2, {}, out);
  }
}
