// ABI 2 and ABI 1 side by side: a library of two metrics written against the
// new headers (tests/plugins/two_metrics.c) and single-table plugins built
// against the frozen ABI 1 header (good_extra.c, summary_exporter.c) load
// into one registry and score; the host checks every registered table and
// reads no field past a table's struct_size.
#include <gtest/gtest.h>

#include <algorithm>
#include <string>
#include <vector>

#include "graspmap/metric_set.hpp"
#include "graspmap/plugin_abi.h"
#include "graspmap/plugin_host.hpp"
#include "plugin_test_util.hpp"

using graspmap::LoadedPlugin;
using graspmap::PluginRegistry;

namespace {

const std::string kTestDir = GRASPMAP_TEST_PLUGIN_DIR;
std::string test_plugin(const std::string& stem) { return kTestDir + "/" + stem + ".so"; }

gm_probes region(uint32_t total, uint32_t occupied) {
  gm_probes p{};
  p.region_total = total;
  p.region_occupied = occupied;
  return p;
}

// In-process ABI 2 libraries for the registrar's checks.
int score_zero(const gm_score_args* a) {
  for (size_t c = 0; c < a->count; ++c) a->scores[c] = 0;
  return GM_OK;
}
const gm_metric kGood = {sizeof(gm_metric), "inproc-good", "", 0, GM_NEEDS_REGION, 0, nullptr, score_zero, 0, 0, nullptr};
const gm_metric kNoScore = {sizeof(gm_metric), "inproc-no-score", "", 0, GM_NEEDS_REGION, 0, nullptr, nullptr, 0, 0, nullptr};

int register_good_and_bad(const gm_registrar* r) {
  EXPECT_EQ(r->struct_size, sizeof(gm_registrar));
  EXPECT_EQ(r->add_metric(r->host, &kNoScore), GM_ERROR);
  r->add_metric(r->host, &kGood);  // GM_ERROR once its name is taken
  return GM_OK;
}
const gm_plugin_library_info kGoodAndBad = {GM_ABI_VERSION, "inproc", "1", register_good_and_bad};

int register_then_fail(const gm_registrar* r) {
  r->add_metric(r->host, &kGood);
  return GM_ERROR;
}
const gm_plugin_library_info kFails = {GM_ABI_VERSION, "inproc-fails", "1", register_then_fail};

// A table of a later ABI 2 host, with a field appended after gpu_formula.
struct LongerMetric {
  gm_metric base;
  uint64_t appended;
};
const LongerMetric kLonger = {{sizeof(LongerMetric), "inproc-longer", "", 0, GM_NEEDS_REGION, 0, nullptr,
                               score_zero, 0, 0, nullptr},
                              0xdeadbeefu};
// A table that ends before gpu_formula: shorter than ABI 2's.
const gm_metric kShort = {offsetof(gm_metric, score), "inproc-short", "", 0, GM_NEEDS_REGION, 0, nullptr,
                          score_zero, 0, 0, nullptr};
int register_longer_and_short(const gm_registrar* r) {
  EXPECT_EQ(r->add_metric(r->host, &kLonger.base), GM_OK);
  EXPECT_EQ(r->add_metric(r->host, &kShort), GM_ERROR);
  return GM_OK;
}
const gm_plugin_library_info kSizes = {GM_ABI_VERSION, "inproc-sizes", "1", register_longer_and_short};

}  // namespace

TEST(PluginAbi, NewTwoMetricLibraryAndOldSingleMetricPluginLoadAndScore) {
  PluginRegistry reg;
  ASSERT_TRUE(reg.load(test_plugin("gmtest_good_extra")));   // ABI 1
  ASSERT_TRUE(reg.load(test_plugin("gmtest_two_metrics")));  // ABI 2: two metrics
  EXPECT_TRUE(reg.notes().empty());
  ASSERT_EQ(reg.plugins().size(), 3u);
  const LoadedPlugin& extra = reg.metric("test-extra");
  const LoadedPlugin& fill = reg.metric("test-fill");
  const LoadedPlugin& clear = reg.metric("test-clear");
  EXPECT_EQ(extra.abi_version, 1u);
  EXPECT_EQ(fill.abi_version, 2u);
  EXPECT_EQ(clear.abi_version, 2u);
  EXPECT_EQ(fill.path, test_plugin("gmtest_two_metrics"));
  EXPECT_EQ(clear.path, fill.path);
  EXPECT_STREQ(fill.version, "2.0.0");
  EXPECT_STREQ(extra.version, "0.0.1");

  auto sel = graspmap::select_metrics(reg, "test-extra,test-fill,test-clear", {"extra_scale=2", "clear_weight=0.5"});
  ASSERT_EQ(sel.size(), 3u);
  const std::vector<gm_probes> probes = {region(10, 3), region(8, 8), region(0, 0), region(7, 1)};
  const gm_metric_context ctx{0.01, 0.08, 0.04, 0.02, 1, 1, 1};
  std::vector<double> scratch(2, 0.0);
  for (const graspmap::SelectedMetric& m : sel) {
    std::vector<double> scores(probes.size(), -1.0);
    char err[128] = "";
    ASSERT_EQ(graspmap::test::score_with(*m.plugin, m.values.data(), &ctx, probes.data(), probes.size(),
                                         scores.data(), scratch.data(), err, sizeof err),
              GM_OK)
        << m.name << ": " << err;
    for (size_t c = 0; c < probes.size(); ++c) {
      const gm_probes& p = probes[c];
      const double share = p.region_total ? double(p.region_occupied) / double(p.region_total) : 0.0;
      double want = share;  // test-fill
      if (m.name == "test-extra") want = p.region_total ? std::min(1.0, 2.0 * p.region_occupied / p.region_total) : 0.0;
      if (m.name == "test-clear") want = 0.5 * (1.0 - share);
      EXPECT_EQ(scores[c], want) << m.name << " candidate " << c;
    }
  }
}

TEST(PluginAbi, OldExporterLoadsThroughTheAdapter) {
  PluginRegistry reg;
  ASSERT_TRUE(reg.load(std::string(GRASPMAP_TEST_EXPORTER_DIR) + "/gmtest_summary_exporter.so"));
  ASSERT_EQ(reg.plugins().size(), 1u);
  const LoadedPlugin& x = reg.exporter("summary");
  EXPECT_EQ(x.abi_version, 1u);
  EXPECT_STREQ(x.exporter()->files, "summary.txt");
}

TEST(PluginAbi, TheSevenBuiltinMetricsAreOneLibrary) {
  const PluginRegistry& reg = graspmap::test::builtin_registry();
  const std::string lib = reg.metric("1").path;
  for (int id = 1; id <= 7; ++id) {
    const LoadedPlugin& m = reg.metric(std::to_string(id));
    EXPECT_EQ(m.path, lib) << id;
    EXPECT_EQ(m.abi_version, GM_ABI_VERSION) << id;
    EXPECT_EQ(m.gpu_formula(), uint32_t(id));
  }
  EXPECT_NE(lib.find("gm_metrics_thesis.so"), std::string::npos) << lib;
}

TEST(PluginAbi, ARefusedTableLeavesTheLibrarysOthers) {
  PluginRegistry reg;
  EXPECT_TRUE(reg.adopt("inproc.so", &kGoodAndBad));
  ASSERT_EQ(reg.notes().size(), 1u);
  EXPECT_EQ(reg.notes()[0].message, "refused: metric 'inproc-no-score': metric has no score callback");
  EXPECT_EQ(reg.metric("inproc-good").path, "inproc.so");
  // The same names again: each table is reported as shadowed.
  EXPECT_FALSE(reg.adopt("again.so", &kGoodAndBad));
  EXPECT_EQ(reg.notes().back().message, "ignored: plugin 'inproc-good' is already provided by inproc.so (first found wins)");
}

TEST(PluginAbi, AFailedRegistrationKeepsNothing) {
  PluginRegistry reg;
  EXPECT_FALSE(reg.adopt("fails.so", &kFails));
  EXPECT_TRUE(reg.plugins().empty());
  ASSERT_EQ(reg.notes().size(), 1u);
  EXPECT_EQ(reg.notes()[0].message, "refused: its registration callback failed (inproc-fails)");
}

TEST(PluginAbi, ReadsOnlyWhatStructSizeCovers) {
  PluginRegistry reg;
  EXPECT_TRUE(reg.adopt("sizes.so", &kSizes));
  const LoadedPlugin& longer = reg.metric("inproc-longer");
  EXPECT_EQ(longer.metric()->struct_size, sizeof(gm_metric));  // the host's copy
  ASSERT_EQ(reg.notes().size(), 1u);
  EXPECT_EQ(reg.notes()[0].message, "refused: metric table is smaller than this ABI's");
}

TEST(PluginAbi, AFutureVersionIsRefusedNamingBoth) {
  PluginRegistry reg;
  const gm_plugin_library_info future = {GM_ABI_VERSION + 1, "future", "1", nullptr};
  EXPECT_FALSE(reg.adopt("future.so", &future));
  ASSERT_EQ(reg.notes().size(), 1u);
  EXPECT_EQ(reg.notes()[0].message, "refused: plugin ABI version 3, but this graspmap speaks 2; rebuild the plugin "
                                    "against this graspmap's plugin_abi.h");
}
