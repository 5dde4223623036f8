// No exception may leave a parallel region of the mesh voxeliser
// (parallel_error.hpp): an allocation that fails inside the winding-number
// classification (forced by the test-only fault point "mesh-classify") must
// end the command with exit 1 and one line, not std::terminate's abort, and
// leave nothing in the output directory.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "run_cli.hpp"

namespace fs = std::filesystem;
using namespace graspmap;

namespace {

using Scratch = test::ScratchDir;

// A closed cube of side 0.2 m, outward faces, written as OBJ.
std::string write_cube(const fs::path& dir) {
  const std::string file = (dir / "cube.obj").string();
  std::ofstream f(file);
  for (int i = 0; i < 8; ++i)
    f << "v " << (i & 1 ? 0.2 : 0.0) << ' ' << (i & 2 ? 0.2 : 0.0) << ' ' << (i & 4 ? 0.2 : 0.0) << '\n';
  // Vertex i + 1 has x = bit 0, y = bit 1, z = bit 2 of i.
  f << "f 1 3 4\nf 1 4 2\n"   // z = 0 (normal -z)
    << "f 5 6 8\nf 5 8 7\n"   // z = 1
    << "f 1 2 6\nf 1 6 5\n"   // y = 0
    << "f 3 7 8\nf 3 8 4\n"   // y = 1
    << "f 1 5 7\nf 1 7 3\n"   // x = 0
    << "f 2 4 8\nf 2 8 6\n";  // x = 1
  return file;
}

bool has(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

bool empty_or_absent(const fs::path& dir) { return !fs::exists(dir) || fs::is_empty(dir); }

}  // namespace

TEST(VoxelizeParallelError, AFailedAllocationInTheClassificationExitsOne) {
  Scratch s;
  const std::string cube = write_cube(s.path);
  for (const char* threads : {"1", "2"}) {
    const fs::path out = s.path / (std::string("o") + threads);
    const test::CliResult r =
        test::run_cli({"plan", "--target", cube, "--leaf", "0.01", "--threads", threads, "--quiet", "--out", out.string()},
                      "GRASPMAP_TEST_FAULT=mesh-classify");
    EXPECT_EQ(r.status, 1) << r.err;  // not std::terminate's abort
    EXPECT_EQ(test::count_lines(r.err), 1u) << r.err;
    EXPECT_EQ(r.err.rfind("graspmap: error:", 0), 0u) << r.err;
    EXPECT_TRUE(has(r.err, "memory")) << r.err;
    EXPECT_TRUE(empty_or_absent(out)) << out;
  }
  // Off by default: the same command succeeds.
  const fs::path out = s.path / "ok";
  const test::CliResult ok = test::run_cli({"plan", "--target", cube, "--leaf", "0.01", "--quiet", "--out", out.string()});
  EXPECT_EQ(ok.status, 0) << ok.err;
  EXPECT_FALSE(empty_or_absent(out));
}
