// Finds, loads and checks plugins (metrics, readers and exporters) through the one C
// entry point of plugin_abi.h.
//
// Search order: every --plugin-dir, then GRASPMAP_PLUGIN_PATH in order, then
// the install directory found relative to the executable
// (<exe>/../<libdir>/graspmap/plugins, which the build tree mirrors). The
// current directory is never searched implicitly. The first plugin of a name
// wins; later ones are reported. A plugin with a wrong ABI version, no entry
// point or an invalid descriptor is refused with its path and the reason, and
// the others are still loaded. A plugin file or folder that is group- or
// world-writable is refused (noted with its path and mode) and skipped.
#pragma once

#include <string>
#include <vector>

#include <cstddef>

#include "graspmap/plugin_abi.h"

namespace graspmap {

// A metric table's GM_GPU_* formula: 0 for a CPU-only metric, and for a
// table from before the field (struct_size ends at `score`).
inline uint32_t metric_gpu_formula(const gm_metric_api* m) {
  if (!m || m->struct_size < offsetof(gm_metric_api, gpu_formula) + sizeof(uint32_t)) return 0;
  return m->gpu_formula;
}

struct LoadedPlugin {
  std::string path;
  const gm_plugin_info* info = nullptr;
  const gm_metric_api* metric() const {
    return info->kind == GM_KIND_METRIC ? static_cast<const gm_metric_api*>(info->api) : nullptr;
  }
  uint32_t gpu_formula() const { return metric_gpu_formula(metric()); }
  const gm_reader_api* reader() const {
    return info->kind == GM_KIND_READER ? static_cast<const gm_reader_api*>(info->api) : nullptr;
  }
  const gm_exporter_api* exporter() const {
    return info->kind == GM_KIND_EXPORTER ? static_cast<const gm_exporter_api*>(info->api) : nullptr;
  }
};

struct PluginNote {
  std::string path;
  std::string message;  // why it was refused or shadowed
};

class PluginRegistry {
 public:
  // Scans the directories in search order and loads every *.so found.
  void discover(const std::vector<std::string>& plugin_dirs);
  // Loads one file; returns false (and records a note) when refused: a
  // group- or world-writable file, no entry point, or a descriptor adopt()
  // refuses.
  bool load(const std::string& path);
  // Registers a descriptor already in this process (what load() does after
  // dlsym; also for fuzzers and tests): checks it and the name/number
  // against those loaded; returns false (and records a note) when refused.
  bool adopt(const std::string& path, const gm_plugin_info* info);

  const std::vector<LoadedPlugin>& plugins() const { return plugins_; }
  const std::vector<PluginNote>& notes() const { return notes_; }
  const std::vector<std::string>& searched() const { return searched_; }

  // A metric by name or thesis number; throws with the list of known ones.
  const LoadedPlugin& metric(const std::string& name_or_id) const;
  // The reader for a source: by --reader name when given, else by prefix or
  // file extension; throws with the list of readers and what they read.
  const LoadedPlugin& reader_for(const std::string& source, const std::string& reader_name) const;
  // Exporters in search order, one per format (the first found of a format wins).
  std::vector<const LoadedPlugin*> exporters() const;
  // The exporter of a format ("ply", "csv", ...); throws with the formats found.
  const LoadedPlugin& exporter(const std::string& format) const;

 private:
  std::vector<LoadedPlugin> plugins_;
  std::vector<PluginNote> notes_;
  std::vector<std::string> searched_;
};

// Directory of the running executable.
std::string executable_dir();
// The default install directory of the plugins (relative to the executable).
std::string default_plugin_dir();

// Checks a descriptor; returns an empty string when valid, else the reason.
std::string check_descriptor(const gm_plugin_info* info);

// Why a plugin file (folder = false) or folder may not be trusted: "" when
// fine or absent, else e.g. "the folder is world-writable (mode 0777); ...".
std::string writable_by_others(const std::string& path, bool folder);

}  // namespace graspmap
