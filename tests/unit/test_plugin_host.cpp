// The plugin host (engine/src/plugin_host.cpp) against test plugins that must
// be refused, one that shadows a built-in and one good extra metric
// (tests/plugins, built into GRASPMAP_TEST_PLUGIN_DIR, never installed), and
// the `graspmap plugins` listing of the same folder.
#include <gtest/gtest.h>
#include <stdlib.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "plugin_test_util.hpp"
#include "graspmap/plugin_abi.h"
#include "graspmap/plugin_host.hpp"

namespace fs = std::filesystem;
using graspmap::LoadedPlugin;
using graspmap::PluginNote;
using graspmap::PluginRegistry;

namespace {

const std::string kTestDir = GRASPMAP_TEST_PLUGIN_DIR;  // the test plugins
const std::string kBuildPluginDir = GRASPMAP_PLUGIN_DIR;  // the built-ins, in the build tree

std::string test_plugin(const std::string& stem) { return kTestDir + "/" + stem + ".so"; }
// The library of the seven built-in metrics as the host finds it: relative
// to the running executable.
std::string installed_metrics() { return graspmap::default_plugin_dir() + "/gm_metrics_thesis.so"; }

const char* const kBad[] = {"gmtest_bad_abi", "gmtest_bad_no_entry", "gmtest_bad_no_score", "gmtest_bad_kind"};

struct Builtin {
  const char* name;
  int id;
};
const Builtin kBuiltins[] = {
    {"superimposition", 1},           {"normals", 2},     {"superimposition+normals", 3},
    {"antipodal", 4},                 {"coplanarity", 5}, {"superimposition+antipodal", 6},
    {"superimposition+coplanarity", 7},
};

// Sets (or unsets) GRASPMAP_PLUGIN_PATH for one test and restores it after.
struct PluginPathEnv {
  std::optional<std::string> saved;
  explicit PluginPathEnv(const char* value = nullptr) {
    if (const char* v = getenv("GRASPMAP_PLUGIN_PATH")) saved = v;
    if (value) setenv("GRASPMAP_PLUGIN_PATH", value, 1);
    else unsetenv("GRASPMAP_PLUGIN_PATH");
  }
  ~PluginPathEnv() {
    if (saved) setenv("GRASPMAP_PLUGIN_PATH", saved->c_str(), 1);
    else unsetenv("GRASPMAP_PLUGIN_PATH");
  }
};

struct TempDir {
  fs::path path;
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "graspmap_plugins_XXXXXX").string();
    if (!mkdtemp(&tmpl[0])) throw std::runtime_error("mkdtemp failed");
    path = tmpl;
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string str() const { return path.string(); }
  // Copies a test plugin in (a copy, so dlopen sees a distinct file).
  std::string add(const std::string& stem) const {
    fs::copy_file(test_plugin(stem), path / (stem + ".so"));
    return (path / (stem + ".so")).string();
  }
};

using graspmap::test::CwdGuard;

using graspmap::test::note_for;

const LoadedPlugin* plugin_named(const PluginRegistry& reg, const std::string& name) {
  for (const LoadedPlugin& p : reg.plugins())
    if (name == p.name) return &p;
  return nullptr;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

std::string metric_error(const PluginRegistry& reg, const std::string& key) {
  try {
    reg.metric(key);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

// ---- refusals -------------------------------------------------------------

TEST(PluginHost, RefusesAnotherAbiVersionNamingBothVersions) {
  PluginRegistry reg;
  EXPECT_FALSE(reg.load(test_plugin("gmtest_bad_abi")));
  ASSERT_EQ(reg.notes().size(), 1u);
  const PluginNote& n = reg.notes()[0];
  EXPECT_EQ(n.path, test_plugin("gmtest_bad_abi"));
  EXPECT_EQ(n.message.rfind("refused: ", 0), 0u) << n.message;
  EXPECT_TRUE(contains(n.message, "ABI version " + std::to_string(GM_ABI_VERSION + 1))) << n.message;
  EXPECT_TRUE(contains(n.message, "speaks " + std::to_string(GM_ABI_VERSION))) << n.message;
  EXPECT_TRUE(reg.plugins().empty());
}

TEST(PluginHost, RefusesASharedObjectWithoutTheEntryPoint) {
  PluginRegistry reg;
  EXPECT_FALSE(reg.load(test_plugin("gmtest_bad_no_entry")));
  ASSERT_EQ(reg.notes().size(), 1u);
  EXPECT_EQ(reg.notes()[0].path, test_plugin("gmtest_bad_no_entry"));
  EXPECT_EQ(reg.notes()[0].message.rfind("refused: ", 0), 0u) << reg.notes()[0].message;
  EXPECT_TRUE(contains(reg.notes()[0].message, GM_PLUGIN_ENTRY)) << reg.notes()[0].message;
  EXPECT_TRUE(reg.plugins().empty());
}

TEST(PluginHost, RefusesInvalidDescriptors) {
  PluginRegistry reg;
  EXPECT_FALSE(reg.load(test_plugin("gmtest_bad_no_score")));
  EXPECT_FALSE(reg.load(test_plugin("gmtest_bad_kind")));
  ASSERT_EQ(reg.notes().size(), 2u);
  EXPECT_EQ(reg.notes()[0].path, test_plugin("gmtest_bad_no_score"));
  EXPECT_EQ(reg.notes()[0].message, "refused: metric has no score callback");
  EXPECT_EQ(reg.notes()[1].path, test_plugin("gmtest_bad_kind"));
  EXPECT_EQ(reg.notes()[1].message, "refused: unknown plugin kind 99");
  EXPECT_TRUE(reg.plugins().empty());
}

TEST(PluginHost, RefusesAFileThatIsNoSharedObject) {
  PluginRegistry reg;
  TempDir d;
  const std::string junk = (d.path / "junk.so").string();
  std::ofstream(junk) << "not an ELF file\n";
  EXPECT_FALSE(reg.load(junk));
  ASSERT_EQ(reg.notes().size(), 1u);
  EXPECT_EQ(reg.notes()[0].path, junk);
  EXPECT_EQ(reg.notes()[0].message.rfind("refused: cannot be loaded: ", 0), 0u) << reg.notes()[0].message;
}

TEST(PluginHost, RefusalsAreNotedAndEverythingElseStillLoads) {
  PluginPathEnv env;
  PluginRegistry reg;
  reg.discover({kTestDir});
  for (const char* bad : kBad) {
    const PluginNote* n = note_for(reg, test_plugin(bad));
    ASSERT_NE(n, nullptr) << bad << " was not reported";
    EXPECT_EQ(n->message.rfind("refused: ", 0), 0u) << n->message;
    for (const LoadedPlugin& p : reg.plugins()) EXPECT_NE(p.path, test_plugin(bad));
  }
  for (const char* name : {"test-future-abi", "test-no-score", "test-kind-99"})
    EXPECT_EQ(plugin_named(reg, name), nullptr) << name;
  // The four refusals and the shadowed built-in, nothing else.
  EXPECT_EQ(reg.notes().size(), 5u);

  const LoadedPlugin* extra = plugin_named(reg, "test-extra");
  ASSERT_NE(extra, nullptr);
  EXPECT_EQ(extra->path, test_plugin("gmtest_good_extra"));
  ASSERT_NE(extra->metric(), nullptr);
  EXPECT_EQ(extra->metric()->id, 0);
  ASSERT_EQ(extra->metric()->param_count, 1u);
  EXPECT_STREQ(extra->metric()->params[0].name, "extra_scale");
  for (const Builtin& b : kBuiltins) EXPECT_NE(plugin_named(reg, b.name), nullptr) << b.name;
  EXPECT_NE(plugin_named(reg, "builtin"), nullptr);  // readers still load
  EXPECT_NE(plugin_named(reg, "octomap"), nullptr);
}

// ---- first found wins -------------------------------------------------------

TEST(PluginHost, PluginDirShadowsTheInstalledBuiltin) {
  PluginPathEnv env;
  PluginRegistry reg;
  reg.discover({kTestDir});
  const std::string dup = test_plugin("gmtest_dup_superimposition");
  const LoadedPlugin& m1 = reg.metric("superimposition");
  EXPECT_EQ(m1.path, dup);
  EXPECT_STREQ(m1.version, "9.9.9-test");
  EXPECT_EQ(&reg.metric("1"), &m1);  // the number follows the winner too
  EXPECT_EQ(note_for(reg, dup), nullptr);
  const PluginNote* n = note_for(reg, installed_metrics());
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->message, "ignored: plugin 'superimposition' is already provided by " + dup + " (first found wins)");
  // The other built-ins come from the install folder as usual.
  EXPECT_EQ(reg.metric("coplanarity").path, installed_metrics());
}

TEST(PluginHost, FirstPluginDirWinsOverALaterOne) {
  PluginPathEnv env;
  PluginRegistry reg;
  reg.discover({kBuildPluginDir, kTestDir});  // the built-ins' folder named first
  const std::string builtin = kBuildPluginDir + "/gm_metrics_thesis.so";
  EXPECT_EQ(reg.metric("superimposition").path, builtin);
  EXPECT_STREQ(reg.metric("superimposition").version, "1.0.0");
  const PluginNote* n = note_for(reg, test_plugin("gmtest_dup_superimposition"));
  ASSERT_NE(n, nullptr);
  EXPECT_EQ(n->message,
            "ignored: plugin 'superimposition' is already provided by " + builtin + " (first found wins)");
}

TEST(PluginHost, PluginPathEntryShadowsTheInstalledBuiltin) {
  PluginPathEnv env(kTestDir.c_str());
  PluginRegistry reg;
  reg.discover({});
  EXPECT_EQ(reg.metric("superimposition").path, test_plugin("gmtest_dup_superimposition"));
  EXPECT_NE(note_for(reg, installed_metrics()), nullptr);
  EXPECT_EQ(reg.metric("test-extra").path, test_plugin("gmtest_good_extra"));
}

// ---- search order -------------------------------------------------------------

TEST(PluginHost, SearchesPluginDirsThenPluginPathInOrderThenInstallDir) {
  TempDir a, b, c, d;
  PluginPathEnv env((a.str() + ":" + b.str()).c_str());
  {
    PluginRegistry reg;
    reg.discover({c.str(), d.str()});
    const std::vector<std::string> want = {c.str(), d.str(), a.str(), b.str(), graspmap::default_plugin_dir()};
    EXPECT_EQ(reg.searched(), want);
    EXPECT_EQ(plugin_named(reg, "test-extra"), nullptr);
  }
  const std::string in_b = b.add("gmtest_good_extra");
  const std::string in_a = a.add("gmtest_good_extra");
  {
    PluginRegistry reg;  // A before B: the order of GRASPMAP_PLUGIN_PATH
    reg.discover({c.str()});
    EXPECT_EQ(reg.metric("test-extra").path, in_a);
    const PluginNote* n = note_for(reg, in_b);
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(n->message, "ignored: plugin 'test-extra' is already provided by " + in_a + " (first found wins)");
  }
  const std::string in_d = d.add("gmtest_good_extra");
  {
    PluginRegistry reg;  // any --plugin-dir before GRASPMAP_PLUGIN_PATH
    reg.discover({c.str(), d.str()});
    EXPECT_EQ(reg.metric("test-extra").path, in_d);
    ASSERT_NE(note_for(reg, in_a), nullptr);
    ASSERT_NE(note_for(reg, in_b), nullptr);
    EXPECT_TRUE(contains(note_for(reg, in_a)->message, "already provided by " + in_d));
    EXPECT_TRUE(contains(note_for(reg, in_b)->message, "already provided by " + in_d));
  }
  {
    PluginPathEnv swapped((b.str() + ":" + a.str()).c_str());
    PluginRegistry reg;
    reg.discover({});
    EXPECT_EQ(reg.metric("test-extra").path, in_b);
  }
}

TEST(PluginHost, EmptyPluginPathEntriesAreNotTheCurrentDirectory) {
  TempDir cwd, a;
  cwd.add("gmtest_good_extra");
  CwdGuard in(cwd.path);
  for (const std::string& value : {std::string(""), std::string(":"), std::string("::"),
                                   ":" + a.str(), a.str() + ":", "::" + a.str() + "::"}) {
    PluginPathEnv env(value.c_str());
    PluginRegistry reg;
    reg.discover({});
    std::vector<std::string> want;
    if (value.find('/') != std::string::npos) want.push_back(a.str());
    want.push_back(graspmap::default_plugin_dir());
    EXPECT_EQ(reg.searched(), want) << "GRASPMAP_PLUGIN_PATH='" << value << "'";
    EXPECT_EQ(plugin_named(reg, "test-extra"), nullptr) << "GRASPMAP_PLUGIN_PATH='" << value << "'";
    for (const PluginNote& n : reg.notes()) ADD_FAILURE() << n.path << ": " << n.message;
  }
}

// ---- metric lookup -------------------------------------------------------------

TEST(PluginHost, MetricLookupByNameAndByNumber) {
  PluginPathEnv env;
  PluginRegistry reg;
  reg.discover({kTestDir});
  for (const Builtin& b : kBuiltins) {
    const LoadedPlugin& by_name = reg.metric(b.name);
    ASSERT_NE(by_name.metric(), nullptr);
    EXPECT_EQ(by_name.metric()->id, b.id) << b.name;
    EXPECT_EQ(&reg.metric(std::to_string(b.id)), &by_name) << b.name;
  }
  EXPECT_EQ(reg.metric("test-extra").path, test_plugin("gmtest_good_extra"));
  // 0 means "no number": it never selects a metric, not even one with id 0.
  EXPECT_TRUE(contains(metric_error(reg, "0"), "unknown metric '0'"));
  EXPECT_TRUE(contains(metric_error(reg, "99"), "unknown metric '99'"));
  // Readers are not metrics.
  EXPECT_TRUE(contains(metric_error(reg, "builtin"), "unknown metric 'builtin'"));
}

TEST(PluginHost, UnknownMetricErrorListsTheKnownOnes) {
  PluginPathEnv env;
  PluginRegistry reg;
  reg.discover({kTestDir});
  const std::string e = metric_error(reg, "no-such-metric");
  EXPECT_TRUE(contains(e, "unknown metric 'no-such-metric'; known metrics: ")) << e;
  for (const Builtin& b : kBuiltins)
    EXPECT_TRUE(contains(e, std::string(b.name) + " (" + std::to_string(b.id) + ")")) << e;
  EXPECT_TRUE(contains(e, "test-extra")) << e;
  EXPECT_FALSE(contains(e, "test-extra (")) << e;  // it has no number
  EXPECT_FALSE(contains(e, "test-no-score")) << e;

  PluginRegistry empty;
  EXPECT_TRUE(contains(metric_error(empty, "7"), "none found")) << metric_error(empty, "7");
}

// ---- the command line ------------------------------------------------------------

struct CliRun {
  int rc = -1;
  std::string out;
};

CliRun run_graspmap(const std::string& args) {
  const std::string cmd = "'" + std::string(GRASPMAP_EXE) + "' " + args + " 2>&1";
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int st = pclose(p);
  r.rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string between(const std::string& s, const std::string& from, const std::string& to) {
  size_t a = s.find(from);
  if (a == std::string::npos) return "";
  a += from.size();
  size_t b = s.find(to, a);
  return s.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

// The path printed under a plugin's listing line ("  NAME   id ...\n      PATH\n").
std::string listed_path(const std::string& section, const std::string& name) {
  size_t at = section.find("\n  " + name + " ");
  if (at == std::string::npos) return "";
  size_t line2 = section.find('\n', at + 1);
  if (line2 == std::string::npos) return "";
  size_t end = section.find('\n', line2 + 1);
  std::string p = section.substr(line2 + 1, end == std::string::npos ? std::string::npos : end - line2 - 1);
  size_t first = p.find_first_not_of(' ');
  return first == std::string::npos ? "" : p.substr(first);
}

// Where the graspmap executable finds its installed plugins.
std::string exe_plugin_dir() {
  fs::path exe = fs::canonical(GRASPMAP_EXE);
  return exe.parent_path().string() + "/../" GRASPMAP_PLUGIN_SUBDIR;
}

TEST(PluginCli, ListsRefusalsAndTheBuiltinsAndExitsZero) {
  PluginPathEnv env;
  CliRun r = run_graspmap("plugins --plugin-dir '" + kTestDir + "'");
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string searched = between(r.out, "searched, in order:\n", "\n\n");
  EXPECT_EQ(searched, "  " + kTestDir + "\n  " + exe_plugin_dir()) << r.out;
  const std::string metrics = "\n" + between(r.out, "metrics:\n", "\nreaders:");
  const std::string notes = between(r.out, "refused or ignored:\n", "\n\n");
  ASSERT_FALSE(notes.empty()) << r.out;
  EXPECT_TRUE(contains(notes, "  " + test_plugin("gmtest_bad_abi") + ": refused: plugin ABI version " +
                                  std::to_string(GM_ABI_VERSION + 1) + ", but this graspmap speaks " +
                                  std::to_string(GM_ABI_VERSION)))
      << r.out;
  EXPECT_TRUE(contains(notes, "  " + test_plugin("gmtest_bad_no_entry") + ": refused: no " GM_PLUGIN_ENTRY "()"))
      << r.out;
  EXPECT_TRUE(contains(notes, "  " + test_plugin("gmtest_bad_no_score") + ": refused: metric has no score callback"))
      << r.out;
  EXPECT_TRUE(contains(notes, "  " + test_plugin("gmtest_bad_kind") + ": refused: unknown plugin kind 99")) << r.out;
  EXPECT_TRUE(contains(notes, "  " + exe_plugin_dir() + "/gm_metrics_thesis.so: ignored: plugin "
                                  "'superimposition' is already provided by " +
                                  test_plugin("gmtest_dup_superimposition")))
      << r.out;
  // All seven names are listed; six from the install folder, the shadowed one from --plugin-dir.
  for (const Builtin& b : kBuiltins) {
    const std::string want = std::string(b.name) == "superimposition"
                                 ? test_plugin("gmtest_dup_superimposition")
                                 : exe_plugin_dir() + "/gm_metrics_thesis.so";
    EXPECT_EQ(listed_path(metrics, b.name), want) << b.name << "\n" << r.out;
  }
  EXPECT_EQ(listed_path(metrics, "test-extra"), test_plugin("gmtest_good_extra")) << r.out;
  EXPECT_TRUE(contains(metrics, "params: extra_scale=1")) << r.out;
}

TEST(PluginCli, RefusedPluginsLeaveAllSevenBuiltinsListed) {
  PluginPathEnv env;
  TempDir bad;
  std::vector<std::string> paths;
  for (const char* stem : kBad) paths.push_back(bad.add(stem));
  CliRun r = run_graspmap("plugins --plugin-dir '" + bad.str() + "'");
  ASSERT_EQ(r.rc, 0) << r.out;
  const std::string metrics = "\n" + between(r.out, "metrics:\n", "\nreaders:");
  for (const Builtin& b : kBuiltins)
    EXPECT_EQ(listed_path(metrics, b.name), exe_plugin_dir() + "/gm_metrics_thesis.so")
        << b.name << "\n" << r.out;
  const std::string notes = between(r.out, "refused or ignored:\n", "\n\n");
  for (const std::string& p : paths) EXPECT_TRUE(contains(notes, "  " + p + ": refused: ")) << p << "\n" << r.out;
  EXPECT_FALSE(contains(notes, "ignored:")) << r.out;
}

TEST(PluginCli, PlanWithAnUnknownMetricNamesTheKnownOnes) {
  PluginPathEnv env;
  TempDir out;
  CliRun r = run_graspmap("plan --target builtin:box --leaf 0.01 --metric no-such-metric --plugin-dir '" + kTestDir +
              "' --out '" + out.str() + "/o' --quiet");
  EXPECT_EQ(r.rc, 1) << r.out;
  EXPECT_TRUE(contains(r.out, "unknown metric 'no-such-metric'; known metrics: ")) << r.out;
  EXPECT_TRUE(contains(r.out, "superimposition+coplanarity (7)")) << r.out;
  EXPECT_TRUE(contains(r.out, "test-extra")) << r.out;
}

TEST(PluginCli, PlanRunsTheExtraMetric) {
  PluginPathEnv env;
  TempDir out;
  CliRun r = run_graspmap("plan --target builtin:box --leaf 0.01 --rolls 1 --metric test-extra --param extra_scale=2"
              " --plugin-dir '" + kTestDir + "' --out '" + out.str() + "' --quiet");
  ASSERT_EQ(r.rc, 0) << r.out;
  std::ifstream f(out.path / "grasps.json");
  std::string json((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(contains(json, "\"name\": \"test-extra\"")) << json.substr(0, 2000);
  EXPECT_TRUE(contains(json, "\"extra_scale\": 2.0")) << json.substr(0, 2000);
}

}  // namespace
