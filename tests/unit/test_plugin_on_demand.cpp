// Plugins open on demand (engine/src/plugin_host.cpp, plugin_manifest.cpp):
// a lookup opens the libraries whose manifests list what it asks for, the
// listing and an unknown name open them all, and a library whose tables
// differ from its manifest is refused.
#include <gtest/gtest.h>
#include <stdlib.h>

#include <algorithm>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include "graspmap/plugin_host.hpp"
#include "plugin_test_util.hpp"

using graspmap::LoadedPlugin;
using graspmap::PluginRegistry;

namespace {

using graspmap::test::NoPluginPath;

const std::string kBuildPluginDir = GRASPMAP_PLUGIN_DIR;
const std::string kManifestDir = GRASPMAP_TEST_MANIFEST_PLUGIN_DIR;

std::string file_name(const std::string& path) { return path.substr(path.rfind('/') + 1); }

std::set<std::string> open_files(const PluginRegistry& reg) {
  std::set<std::string> out;
  for (const auto& [path, open] : reg.files())
    if (open) out.insert(file_name(path));
  return out;
}

size_t file_count(const PluginRegistry& reg) { return reg.files().size(); }

size_t open_count(const PluginRegistry& reg) {
  size_t n = 0;
  for (const auto& file : reg.files()) n += file.second;
  return n;
}

}  // namespace

TEST(PluginOnDemand, DiscoveryOpensNoBuiltinLibrary) {
  NoPluginPath env;
  PluginRegistry reg;
  reg.discover({});
  EXPECT_GE(file_count(reg), 8u);  // six exporters, the metrics, the readers
  EXPECT_TRUE(open_files(reg).empty());
  EXPECT_TRUE(reg.notes().empty());
}

TEST(PluginOnDemand, ARunOpensItsMetricReaderAndExporterOnly) {
  NoPluginPath env;
  PluginRegistry reg;
  reg.discover({});
  EXPECT_EQ(reg.metric("7").name, std::string("superimposition+coplanarity"));
  EXPECT_EQ(reg.metric("antipodal").metric()->id, 4);
  EXPECT_EQ(std::string(reg.reader_for("/some/where/target.BT", "").name), "octomap");
  EXPECT_EQ(std::string(reg.exporter("json").exporter()->format), "json");
  EXPECT_EQ(open_files(reg),
            (std::set<std::string>{"gm_metrics_thesis.so", "gm_readers_octomap.so", "gm_exporters_json.so"}));
  // A reader by prefix, and by --reader name, open just that library.
  EXPECT_EQ(std::string(reg.reader_for("builtin:box", "").name), "builtin");
  EXPECT_EQ(open_files(reg).count("gm_readers_builtin.so"), 1u);
  EXPECT_EQ(open_files(reg).size(), 4u);
}

TEST(PluginOnDemand, TheTablesHandedOutStayValidAsMoreLibrariesOpen) {
  NoPluginPath env;
  PluginRegistry reg;
  reg.discover({});
  const LoadedPlugin& m = reg.metric("1");
  const LoadedPlugin* before = &m;
  reg.exporters();  // opens every exporter library
  reg.reader_for("x.bt", "");
  EXPECT_EQ(&reg.metric("superimposition"), before);
  EXPECT_STREQ(before->name, "superimposition");
}

TEST(PluginOnDemand, ExportersOpenEveryExporterAndKeepTheSearchOrder) {
  NoPluginPath env;
  PluginRegistry reg;
  reg.discover({});
  reg.exporter("png");  // opened first, listed in its place
  std::vector<std::string> formats;
  for (const LoadedPlugin* p : reg.exporters()) formats.push_back(p->exporter()->format);
  const std::vector<std::string> by_file{"csv", "html", "json", "ot", "ply", "png"};
  EXPECT_EQ(formats, by_file);
  for (const std::string& f : open_files(reg)) EXPECT_EQ(f.rfind("gm_exporters_", 0), 0u) << f;
}

TEST(PluginOnDemand, TheListingOpensEverything) {
  NoPluginPath env;
  PluginRegistry reg;
  reg.discover({});
  reg.reader_for("a.bt", "");
  size_t metrics = 0, readers = 0;
  size_t last_order = 0;
  for (const LoadedPlugin& p : reg.plugins()) {
    metrics += p.metric() != nullptr;
    readers += p.reader() != nullptr;
    EXPECT_LE(last_order, p.file_order) << p.name;  // search order, whatever opened first
    last_order = p.file_order;
  }
  EXPECT_GE(metrics, 7u);  // the thesis seven; the wrench metric where Qhull was found
  EXPECT_GE(readers, 3u);  // octomap, builtin, binvox; mesh and cloud where built
  EXPECT_EQ(open_count(reg), file_count(reg));
}

TEST(PluginOnDemand, AnUnknownNameOpensEverythingAndListsTheKnownOnes) {
  NoPluginPath env;
  PluginRegistry reg;
  reg.discover({});
  try {
    reg.metric("no-such-metric");
    FAIL() << "no error";
  } catch (const std::exception& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("unknown metric 'no-such-metric'"), std::string::npos) << msg;
    EXPECT_NE(msg.find("superimposition+coplanarity (7)"), std::string::npos) << msg;
    EXPECT_NE(msg.find("antipodal (4)"), std::string::npos) << msg;
  }
  EXPECT_EQ(open_count(reg), file_count(reg));
  EXPECT_THROW(reg.exporter("svg"), std::exception);
  EXPECT_THROW(reg.reader_for("a.unknown-extension", ""), std::exception);
}

TEST(PluginOnDemand, AManifestListingItsTablesOpensOnlyForThem) {
  NoPluginPath env;
  PluginRegistry reg;
  reg.discover({kManifestDir + "/right"});
  EXPECT_TRUE(open_files(reg).empty());
  EXPECT_EQ(reg.metric("test-clear").path, kManifestDir + "/right/gmtest_manifest_right.so");
  EXPECT_EQ(open_files(reg), std::set<std::string>{"gmtest_manifest_right.so"});
  EXPECT_STREQ(reg.metric("test-fill").version, "2.0.0");
}

TEST(PluginOnDemand, ALibraryWhoseTablesDifferFromItsManifestIsRefused) {
  NoPluginPath env;
  PluginRegistry reg;
  reg.discover({kManifestDir + "/wrong"});
  const std::string path = kManifestDir + "/wrong/gmtest_manifest_wrong.so";
  EXPECT_THROW(reg.metric("test-fill"), std::exception);
  const graspmap::PluginNote* n = graspmap::test::note_for(reg, path);
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->message.rfind("refused: its tables differ from its manifest", 0), 0u) << n->message;
  for (const LoadedPlugin& p : reg.plugins()) EXPECT_NE(p.path, path) << p.name;
}

TEST(PluginOnDemand, TwoManifestsNamingOneTableOpenEverythingAtDiscovery) {
  NoPluginPath env;
  PluginRegistry reg;
  // The build's folder named twice (once through --plugin-dir, once as the
  // install folder): every table twice, so first found wins as before.
  reg.discover({kBuildPluginDir + "/."});
  EXPECT_EQ(open_count(reg), file_count(reg));
  EXPECT_EQ(reg.metric("7").path, kBuildPluginDir + "/./gm_metrics_thesis.so");
  const graspmap::PluginNote* n = graspmap::test::note_for(reg, graspmap::default_plugin_dir() + "/gm_metrics_thesis.so");
  ASSERT_NE(n, nullptr);
  EXPECT_NE(n->message.find("first found wins"), std::string::npos) << n->message;
}
