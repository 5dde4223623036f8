// Probe terms a run did not compute are left out of every output, never
// written as 0 (outputs.md, grasps.json `terms`): the region terms are
// always computed, `collisions` when a metric needs the body, the five ray
// terms when one needs the jaw rays; a multi-metric run computes (and
// writes, in every metric's folder) the union. Checked in grasps.json of
// plan and local, grasps.csv, the local printout, map.html's data and the
// exporter ABI (gm_run_view.terms_computed), on every backend.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "run_cli.hpp"

// Parsed in file order: the key order of `terms` is part of the contract.
using json = nlohmann::ordered_json;

namespace {

const std::string kBox = "builtin:box:0.2x0.1x0.06";
const std::vector<std::string> kRegion = {"region_total", "region_occupied"};
const std::vector<std::string> kBoxTerms = {"region_total", "region_occupied", "collisions"};
const std::vector<std::string> kAll = {"region_total", "region_occupied", "collisions", "rays",
                                       "hits",         "hits_left",       "hits_right", "hits_with_normal"};

std::vector<std::string> keys(const json& o) {
  std::vector<std::string> k;
  for (auto it = o.begin(); it != o.end(); ++it) k.push_back(it.key());
  return k;
}

// A CSV line's fields, an empty last field included.
std::vector<std::string> fields(const std::string& line) {
  std::vector<std::string> f(1);
  for (char c : line) {
    if (c == ',') f.emplace_back();
    else f.back() += c;
  }
  return f;
}

std::vector<std::string> lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

// The roll lines of `local`'s printout, as words: roll, score, rank,
// occupied/total, collisions, hits left/right, hits with a normal.
std::vector<std::vector<std::string>> roll_rows(const std::string& out) {
  std::vector<std::vector<std::string>> rows;
  for (const std::string& l : lines(out)) {
    std::istringstream in(l);
    std::vector<std::string> w;
    for (std::string x; in >> x;) w.push_back(x);
    if (w.size() == 7 && w[0].find('.') != std::string::npos && w[1].find('.') != std::string::npos)
      rows.push_back(w);
  }
  return rows;
}

json grasps_json(const std::string& dir) { return json::parse(graspmap::test::slurp(dir + "/grasps.json")); }

// The viewer's embedded data (the gm-data script of map.html).
json viewer_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"gm-data\">";
  const size_t a = html.find(open);
  if (a == std::string::npos) throw std::runtime_error("map.html has no gm-data script");
  const size_t b = html.find("</script>", a);
  return json::parse(html.substr(a + open.size(), b - a - open.size()));
}

bool have_html_exporter() {
  static const bool have = graspmap::test::run_cli({"plugins"}).out.find("format html") != std::string::npos;
  return have;
}

graspmap::test::CliResult plan(const std::string& metric, const std::string& out, const std::string& formats,
                               std::vector<std::string> extra = {}, const std::string& env = "") {
  std::vector<std::string> a = {"plan",    "--target", kBox,    "--leaf", "0.01", "--metric", metric,
                                "--formats", formats,  "--out", out,      "--quiet"};
  a.insert(a.end(), extra.begin(), extra.end());
  return graspmap::test::run_cli(a, env);
}

}  // namespace

TEST(UncomputedTerms, SuperimpositionAloneWritesNoRayTerms) {
  const std::string d = graspmap::test::temp_dir();
  auto r = plan("1", d, "json,csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = grasps_json(d);
  ASSERT_FALSE(j["grasps"].empty());
  for (const json& g : j["grasps"]) EXPECT_EQ(keys(g["terms"]), kBoxTerms) << g["terms"].dump();
  // grasps.csv: the header of every run, and an empty field exactly where a
  // term was not computed.
  const std::vector<std::string> ls = lines(graspmap::test::slurp(d + "/grasps.csv"));
  ASSERT_EQ(ls.size(), j["grasps"].size() + 1);
  const std::vector<std::string> head = fields(ls[0]);
  ASSERT_EQ(head.size(), 31u);
  ASSERT_EQ(std::vector<std::string>(head.end() - 8, head.end()), kAll);
  for (size_t n = 0; n < j["grasps"].size(); ++n) {
    const std::vector<std::string> f = fields(ls[n + 1]);
    ASSERT_EQ(f.size(), head.size()) << ls[n + 1];
    const json& t = j["grasps"][n]["terms"];
    for (size_t c = 0; c < 8; ++c) {
      const std::string& name = kAll[c];
      const std::string& cell = f[f.size() - 8 + c];
      if (t.contains(name))
        EXPECT_EQ(cell, std::to_string(t[name].get<uint32_t>())) << name << " of row " << n + 1;
      else
        EXPECT_EQ(cell, "") << name << " of row " << n + 1;
    }
    for (size_t c = 0; c < f.size() - 5; ++c) EXPECT_FALSE(f[c].empty()) << head[c] << " of row " << n + 1;
  }
}

TEST(UncomputedTerms, MetricsThatWalkRaysWriteEveryTerm) {
  // Metric 7 needs no contact angles, but the rays are walked and each hit
  // looked up among the surface voxels, so hits_with_normal is computed too.
  const std::string d = graspmap::test::temp_dir();
  auto r = plan("7", d, "json,csv");
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = grasps_json(d);
  ASSERT_FALSE(j["grasps"].empty());
  for (const json& g : j["grasps"]) {
    EXPECT_EQ(keys(g["terms"]), kAll) << g["terms"].dump();
    EXPECT_GT(g["terms"]["rays"].get<uint32_t>(), 0u);
  }
  for (const std::string& l : lines(graspmap::test::slurp(d + "/grasps.csv")))
    for (const std::string& f : fields(l)) EXPECT_FALSE(f.empty()) << l;
}

TEST(UncomputedTerms, AMultiMetricRunWritesTheUnionInEveryFolder) {
  const std::string d = graspmap::test::temp_dir();
  auto both = plan("1,5", d + "/both", "json,csv");
  ASSERT_EQ(both.status, 0) << both.err;
  auto alone = plan("1", d + "/alone", "json");
  ASSERT_EQ(alone.status, 0) << alone.err;
  for (const char* m : {"superimposition", "coplanarity"}) {
    const json j = grasps_json(d + "/both/" + m);
    ASSERT_FALSE(j["grasps"].empty()) << m;
    for (const json& g : j["grasps"]) EXPECT_EQ(keys(g["terms"]), kAll) << m << ": " << g["terms"].dump();
    for (const std::string& l : lines(graspmap::test::slurp(d + "/both/" + m + "/grasps.csv")))
      for (const std::string& f : fields(l)) EXPECT_FALSE(f.empty()) << m << ": " << l;
  }
  // The rays the other metric asked for change nothing else: metric 1's
  // grasps are those of metric 1 alone, with the ray terms added.
  json a = grasps_json(d + "/alone"), b = grasps_json(d + "/both/superimposition");
  ASSERT_EQ(a["grasps"].size(), b["grasps"].size());
  for (json& g : b["grasps"])
    for (size_t c = 3; c < kAll.size(); ++c) g["terms"].erase(kAll[c]);
  EXPECT_EQ(a["grasps"], b["grasps"]);
}

TEST(UncomputedTerms, ARegionOnlyMetricLeavesCollisionsOut) {
  // test-extra (tests/plugins/good_extra.c) needs GM_NEEDS_REGION alone.
  const std::string d = graspmap::test::temp_dir();
  auto r = plan("test-extra", d, "json,csv", {"--plugin-dir", GRASPMAP_TEST_PLUGIN_DIR});
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = grasps_json(d);
  ASSERT_FALSE(j["grasps"].empty());
  for (const json& g : j["grasps"]) EXPECT_EQ(keys(g["terms"]), kRegion) << g["terms"].dump();
  const std::vector<std::string> ls = lines(graspmap::test::slurp(d + "/grasps.csv"));
  ASSERT_GT(ls.size(), 1u);
  const std::vector<std::string> f = fields(ls[1]);
  ASSERT_EQ(f.size(), 31u);
  EXPECT_FALSE(f[23].empty());  // region_total
  EXPECT_FALSE(f[24].empty());  // region_occupied
  for (size_t c = 25; c < 31; ++c) EXPECT_EQ(f[c], "") << c;
}

TEST(UncomputedTerms, LocalWritesAndPrintsNoRayTermsForSuperimposition) {
  auto local = [](const std::string& metric, const std::string& out) {
    return graspmap::test::run_cli({"local", "--target", kBox, "--leaf", "0.01", "--rolls", "4", "--at", "0.005",
                                    "0.005", "0.025", "--metric", metric, "--out", out});
  };
  const std::string d = graspmap::test::temp_dir();
  auto r = local("1", d);
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = grasps_json(d);
  ASSERT_EQ(j["grasps"].size(), 4u);
  for (const json& g : j["grasps"]) EXPECT_EQ(keys(g["terms"]), kBoxTerms) << g["terms"].dump();
  // The printout: one line per roll, the region and collisions as numbers,
  // the hits and hits with a normal as "-".
  std::vector<std::vector<std::string>> rows = roll_rows(r.out);
  ASSERT_EQ(rows.size(), 4u) << r.out;
  for (size_t k = 0; k < 4; ++k) {
    const std::vector<std::string>& w = rows[k];
    const json& t = j["grasps"][k]["terms"];
    EXPECT_EQ(w[3], std::to_string(t["region_occupied"].get<uint32_t>()) + "/" +
                        std::to_string(t["region_total"].get<uint32_t>()))
        << r.out;
    EXPECT_EQ(w[4], std::to_string(t["collisions"].get<uint32_t>())) << r.out;
    EXPECT_EQ(w[5], "-/-") << r.out;
    EXPECT_EQ(w[6], "-") << r.out;
  }
  // With metric 2 every term is computed, written and printed.
  const std::string d2 = graspmap::test::temp_dir();
  auto all = local("2", d2);
  ASSERT_EQ(all.status, 0) << all.err;
  const json j2 = grasps_json(d2);
  for (const json& g : j2["grasps"]) EXPECT_EQ(keys(g["terms"]), kAll) << g["terms"].dump();
  rows = roll_rows(all.out);
  ASSERT_EQ(rows.size(), 4u) << all.out;
  for (size_t k = 0; k < 4; ++k) {
    const json& t = j2["grasps"][k]["terms"];
    EXPECT_EQ(rows[k][5], std::to_string(t["hits_left"].get<uint32_t>()) + "/" +
                              std::to_string(t["hits_right"].get<uint32_t>()))
        << all.out;
    EXPECT_EQ(rows[k][6], std::to_string(t["hits_with_normal"].get<uint32_t>())) << all.out;
  }
}

TEST(UncomputedTerms, TheViewerCarriesOnlyTheComputedTerms) {
  if (!have_html_exporter()) GTEST_SKIP() << "the html exporter is not built (no three.js)";
  for (const std::string metric : {"1", "7"}) {
    const std::string d = graspmap::test::temp_dir();
    auto r = plan(metric, d, "json,html");
    ASSERT_EQ(r.status, 0) << r.err;
    const json j = grasps_json(d);
    const json v = viewer_data(graspmap::test::slurp(d + "/map.html"));
    ASSERT_EQ(v["grasps"].size(), j["grasps"].size());
    ASSERT_FALSE(v["grasps"].empty());
    for (size_t n = 0; n < v["grasps"].size(); ++n) {
      ASSERT_TRUE(v["grasps"][n].contains("terms")) << metric << ": " << v["grasps"][n].dump();
      EXPECT_EQ(keys(v["grasps"][n]["terms"]), metric == "1" ? kBoxTerms : kAll) << metric;
      EXPECT_EQ(v["grasps"][n]["terms"], j["grasps"][n]["terms"]) << metric;
    }
  }
}

TEST(UncomputedTerms, ExporterPluginsGetTheSetThroughTheRunView) {
  // tests/exporters/summary_exporter.c prints gm_run_view.terms_computed.
  for (const auto& [metric, want] : std::vector<std::pair<std::string, std::string>>{
           {"1", "terms_computed 0x7\n"}, {"7", "terms_computed 0xff\n"}, {"1,5", "terms_computed 0xff\n"}}) {
    const std::string d = graspmap::test::temp_dir();
    auto r = plan(metric, d, "summary", {"--plugin-dir", GRASPMAP_TEST_EXPORTER_DIR});
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string s =
        graspmap::test::slurp(d + (metric == "1,5" ? "/superimposition" : "") + "/summary.txt");
    EXPECT_NE(s.find(want), std::string::npos) << metric << ":\n" << s;
  }
}

TEST(UncomputedTerms, EveryBackendComputesTheSameSet) {
  const std::string d = graspmap::test::temp_dir();
  auto base = plan("1", d + "/cpu", "json,csv");
  ASSERT_EQ(base.status, 0) << base.err;
  auto strip = [](json j) {
    j.erase("engine");
    j.erase("run");
    j.erase("seconds");
    return j;
  };
  const json want = strip(grasps_json(d + "/cpu"));
  for (const json& g : want["grasps"]) ASSERT_EQ(keys(g["terms"]), kBoxTerms);
  const std::string csv = graspmap::test::slurp(d + "/cpu/grasps.csv");
  struct Run {
    std::string name, env;
    std::vector<std::string> args;
  };
  std::vector<Run> runs = {{"reference", "", {"--backend", "reference"}},
                           {"sparse", "", {"--layout", "sparse"}},
                           {"cuda", "GRASPMAP_CUDA_EMULATE=1", {"--backend", "cuda"}},
                           {"mpi", "", {"--backend", "mpi"}}};  // one rank without a launcher
#ifdef GRASPMAP_MPIEXEC
  runs.push_back({"mpi2",
                  "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "
                  "OMPI_MCA_btl_vader_single_copy_mechanism=none timeout 120 " +
                      graspmap::test::quote(GRASPMAP_MPIEXEC) + " -np 2 --oversubscribe --bind-to none",
                  {"--backend", "mpi", "--threads", "1"}});
#endif
  for (const Run& run : runs) {
    auto r = plan("1", d + "/" + run.name, "json,csv", run.args, run.env);
    ASSERT_EQ(r.status, 0) << run.name << ": " << r.err;
    EXPECT_EQ(strip(grasps_json(d + "/" + run.name)), want) << run.name;
    EXPECT_EQ(graspmap::test::slurp(d + "/" + run.name + "/grasps.csv"), csv) << run.name;
  }
}
