// `plan --backend mpi` under mpirun: 1, 2 and 3 ranks on one
// machine write the files of one process (map.ply and map.ot byte for byte,
// grasps.json but for its engine, run and seconds fields), and an error on
// one rank, or on all, ends every rank with one line. Skips when the build
// has no MPI (GRASPMAP_MPIEXEC undefined, e.g. the ASan preset).
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "run_cli.hpp"

using nlohmann::json;

namespace {

#ifdef GRASPMAP_MPIEXEC
// The launcher as CI runs it: as root, more ranks than cores, no binding (each
// rank's OpenMP threads may use every core), shared memory between ranks
// without the single-copy mechanism that containers often forbid. `timeout`
// turns a hang into a failure.
std::string mpirun(int np, const std::string& env = "") {
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_btl_vader_single_copy_mechanism=none " +
         env + (env.empty() ? "" : " ") + "timeout 120 " + graspmap::test::quote(GRASPMAP_MPIEXEC) + " -np " +
         std::to_string(np) + " --oversubscribe --bind-to none";
}

json without_run_fields(json j) {
  j.erase("engine");
  j.erase("run");
  j.erase("seconds");
  return j;
}

size_t graspmap_lines(const std::string& err) {
  size_t n = 0, at = 0;
  while ((at = err.find("graspmap:", at)) != std::string::npos) ++n, ++at;
  return n;
}

// Two metrics (the gather carries one score array per metric), a small
// satellite at 2 cm: 25858 surface voxels x 3 rolls, under a second a run.
std::vector<std::string> plan_args(const std::string& out, const std::string& backend,
                                   const std::string& metric = "1,7") {
  return {"plan",     "--target", "builtin:satellite", "--leaf",    "0.02",  "--gripper", "simple",
          "--metric", metric,     "--rolls",           "3",         "--top", "20",        "--threads",
          "1",        "--formats", "ply,ot,json",      "--backend", backend, "--out",     out,
          "--quiet"};
}
#endif

}  // namespace

TEST(Mpi, OneTwoThreeRanksWriteTheFilesOfOneProcess) {
#ifndef GRASPMAP_MPIEXEC
  GTEST_SKIP() << "built without MPI: --backend mpi runs as one rank";
#else
  const std::string d = graspmap::test::temp_dir();
  auto base = graspmap::test::run_cli(plan_args(d + "/single", "cpu"));
  ASSERT_EQ(base.status, 0) << base.err;
  struct Run {
    std::string name, env;
    int ranks;
  };
  // "mpi0": --backend mpi without a launcher runs as one rank.
  std::vector<Run> runs{{"mpi0", "", 1}, {"np1", mpirun(1), 1}, {"np2", mpirun(2), 2}, {"np3", mpirun(3), 3}};
  for (const Run& run : runs) {
    auto r = graspmap::test::run_cli(plan_args(d + "/" + run.name, "mpi"), run.env);
    ASSERT_EQ(r.status, 0) << run.name << ": " << r.err;
    for (const char* metric : {"superimposition", "superimposition+coplanarity"}) {
      const std::string a = d + "/single/" + metric, b = d + "/" + run.name + "/" + metric;
      const std::string ply = graspmap::test::slurp(a + "/map.ply");
      ASSERT_GT(ply.size(), 1000u) << a;
      EXPECT_EQ(ply, graspmap::test::slurp(b + "/map.ply")) << run.name << " " << metric;
      EXPECT_EQ(graspmap::test::slurp(a + "/map.ot"), graspmap::test::slurp(b + "/map.ot")) << run.name;
      json ja = json::parse(graspmap::test::slurp(a + "/grasps.json"));
      json jb = json::parse(graspmap::test::slurp(b + "/grasps.json"));
      EXPECT_FALSE(ja["grasps"].empty());
      EXPECT_EQ(without_run_fields(ja), without_run_fields(jb)) << run.name << " " << metric;
      EXPECT_EQ(jb["engine"]["backend"], "mpi");
      EXPECT_EQ(jb["engine"]["threads"], run.ranks) << run.name;  // summed over ranks, one each
    }
  }
#endif
}

TEST(Mpi, AnErrorOnAnyRankEndsEveryRankWithOneLine) {
#ifndef GRASPMAP_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const std::string d = graspmap::test::temp_dir();
  // Only rank 2 of 3 fails (a test metric that fails where GMTEST_FAIL_ON_RANK
  // names its rank): the others must not wait for it forever.
  auto args = plan_args(d + "/fail", "mpi", "test-fail-on-rank");
  args.insert(args.end(), {"--plugin-dir", GRASPMAP_MPI_TEST_PLUGIN_DIR});
  auto r = graspmap::test::run_cli(args, mpirun(3, "GMTEST_FAIL_ON_RANK=2"));
  EXPECT_NE(r.status, 0) << r.err;
  EXPECT_NE(r.status, 124) << "hung: " << r.err;
  EXPECT_EQ(graspmap_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("graspmap: error: rank 2 of 3: metric 'test-fail-on-rank' failed: injected failure on rank 2"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::ifstream(d + "/fail/grasps.json"));
  EXPECT_FALSE(std::ifstream(d + "/fail/map.ply"));

  // The same error on every rank: one line, worded as a single process words it.
  r = graspmap::test::run_cli({"plan", "--target", d + "/missing.bt", "--backend", "mpi", "--out", d + "/m"},
                              mpirun(2));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(graspmap_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("graspmap: error: "), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("rank "), std::string::npos) << r.err;

  // Several ranks without --backend mpi would each write the same files.
  r = graspmap::test::run_cli({"plan", "--out", d + "/cpu", "--quiet"}, mpirun(2));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(graspmap_lines(r.err), 1u) << r.err;
  EXPECT_NE(r.err.find("add --backend mpi"), std::string::npos) << r.err;
#endif
}

// --depths: every rank sweeps its block at each depth, and each depth's
// block of terms and scores is gathered into its place.
TEST(Mpi, DepthsGatherEveryDepthOfEveryBlock) {
#ifndef GRASPMAP_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const std::string d = graspmap::test::temp_dir();
  auto with_depths = [](std::vector<std::string> a) {
    a.insert(a.end(), {"--depths", "0.01,0,-0.005"});
    return a;
  };
  auto base = graspmap::test::run_cli(with_depths(plan_args(d + "/single", "cpu")));
  ASSERT_EQ(base.status, 0) << base.err;
  auto r = graspmap::test::run_cli(with_depths(plan_args(d + "/np3", "mpi")), mpirun(3));
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* metric : {"superimposition", "superimposition+coplanarity"}) {
    const std::string a = d + "/single/" + metric, b = d + "/np3/" + metric;
    const std::string ply = graspmap::test::slurp(a + "/map.ply");
    ASSERT_NE(ply.find("property double best_depth"), std::string::npos) << a;
    EXPECT_EQ(ply, graspmap::test::slurp(b + "/map.ply")) << metric;
    EXPECT_EQ(without_run_fields(json::parse(graspmap::test::slurp(a + "/grasps.json"))),
              without_run_fields(json::parse(graspmap::test::slurp(b + "/grasps.json"))))
        << metric;
  }
#endif
}

// `simulate --backend mpi`: the trials split over the ranks as plan splits
// voxels, gathered in trial order; 7 trials over 2 and 3 ranks (uneven
// blocks) give the files of a 1-thread run, but for engine, run, seconds and
// trials_per_second. A refusal is one line from rank 0 and writes nothing.
TEST(Mpi, SimulateOverTwoAndThreeRanksWritesTheTrialsOfOneThread) {
#if !defined(GRASPMAP_MPIEXEC) || !defined(GRASPMAP_HAVE_MUJOCO)
  GTEST_SKIP() << "built without MPI or without MuJoCo";
#else
  const std::string d = graspmap::test::temp_dir();
  auto args = [&](const std::string& out, const std::string& backend) {
    return std::vector<std::string>{"simulate",  "--target", "builtin:box:0.03x0.03x0.3", "--metric", "7,1",
                                    "--candidates", "sample:7", "--threads", "1",           "--backend", backend, "--mass", "2",
                                    "--quiet",   "--out",    out};
  };
  auto without_timing = [](json j) {
    for (const char* k : {"engine", "run", "seconds", "trials_per_second"}) j.erase(k);
    return j;
  };
  auto one = graspmap::test::run_cli(args(d + "/one", "cpu"));
  ASSERT_EQ(one.status, 0) << one.err;
  const json trials = json::parse(graspmap::test::slurp(d + "/one/trials.json"));
  ASSERT_EQ(trials["trials"].size(), 7u);
  size_t successes = 0;
  for (const json& t : trials["trials"]) successes += t["success"].get<bool>();
  EXPECT_GT(successes, 0u);  // a mix of outcomes, so the gather's order shows
  EXPECT_LT(successes, 7u);
  for (int np : {2, 3}) {
    const std::string out = d + "/np" + std::to_string(np);
    auto r = graspmap::test::run_cli(args(out, "mpi"), mpirun(np));
    ASSERT_EQ(r.status, 0) << np << ": " << r.err;
    for (const char* f : {"trials.json", "summary.json"})
      EXPECT_EQ(without_timing(json::parse(graspmap::test::slurp(d + "/one/" + f))),
                without_timing(json::parse(graspmap::test::slurp(out + "/" + f))))
          << np << " ranks: " << f;
    EXPECT_EQ(graspmap::test::slurp(d + "/one/trials.csv"), graspmap::test::slurp(out + "/trials.csv")) << np;
    EXPECT_EQ(json::parse(graspmap::test::slurp(out + "/trials.json"))["engine"]["threads"], np);  // summed
  }

  std::vector<std::string> bad = args(d + "/bad", "mpi");
  bad[6] = "sample:0";
  auto r = graspmap::test::run_cli(bad, mpirun(2));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(graspmap_lines(r.err), 1u) << r.err;
  EXPECT_FALSE(std::ifstream(d + "/bad/trials.json"));
#endif
}
