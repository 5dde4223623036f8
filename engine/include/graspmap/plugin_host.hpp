// Finds, loads and checks plugins (metrics, readers and exporters) through the one C
// entry point of plugin_abi.h.
//
// Search order: every --plugin-dir, then GRASPMAP_PLUGIN_PATH in order, then
// the install directory found relative to the executable
// (<exe>/../<libdir>/graspmap/plugins, which the build tree mirrors). The
// current directory is never searched implicitly. The first metric, reader or
// exporter of a name wins; later ones are reported. A library with a wrong
// ABI version, no entry point or an invalid descriptor is refused with its
// path and the reason, and the others are still loaded; so is each table a
// library registers that the host refuses. A plugin file or folder that is
// group- or world-writable is refused (noted with its path and mode) and
// skipped. ABI 1 plugins (graspmap/abi/v1.h) load as before: the host adapts
// their tables to ABI 2's.
//
// Libraries open on demand: discovery reads each file's manifest
// (GM_PLUGIN_MANIFEST) without loading it, and a lookup opens the libraries
// whose manifests list what it asks for; an unknown name opens every library
// before it is refused, so the message lists them all. Every library is
// opened while discovering when some file has no manifest or two manifests
// could answer one lookup (the same name, number, format, extension, or
// overlapping prefixes): first found wins, as the search order says. A
// registry is not safe to use from two threads at once (a lookup may open a
// library).
#pragma once

#include <deque>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <cstddef>

#include "graspmap/plugin_abi.h"

namespace graspmap {

enum class PluginKind { metric, reader, exporter };

// One metric, reader or exporter, as the host holds it: a copy of its table
// in ABI 2 form (only what the plugin's struct_size covers is read, the rest
// stays zero), whatever ABI the plugin was built against. Call it through
// score() / read() / export_run(), which also reach an ABI 1 callback.
struct LoadedPlugin {
  std::string path;           // the shared object it came from
  uint32_t abi_version = 0;   // the ABI that shared object was built against
  PluginKind kind = PluginKind::metric;
  const char* name = "";      // the table's name (ABI 1: the descriptor's)
  const char* version = "";   // its library's version
  size_t file_order = 0;      // its file's place in the search order

  const gm_metric* metric() const { return kind == PluginKind::metric ? &metric_table : nullptr; }
  const gm_reader* reader() const { return kind == PluginKind::reader ? &reader_table : nullptr; }
  const gm_exporter* exporter() const { return kind == PluginKind::exporter ? &exporter_table : nullptr; }
  // The metric's GM_GPU_* formula: 0 for a CPU-only metric (and a non-metric).
  uint32_t gpu_formula() const { return metric() ? metric_table.gpu_formula : 0; }

  int score(const gm_score_args& args) const;
  int read(const gm_read_args& args) const;
  int export_run(const gm_export_args& args) const;

  gm_metric metric_table{};
  gm_reader reader_table{};
  gm_exporter exporter_table{};
  // An ABI 1 table's callback (its own signature); the table copy's is NULL.
  void (*abi1_callback)() = nullptr;
};

// One line of a library's manifest: a table it registers, with what lookups
// match (metric: its number; reader: extensions and prefixes, comma lists;
// exporter: its format in `first`).
struct ManifestEntry {
  PluginKind kind = PluginKind::metric;
  std::string name, first, second;
};

struct PluginNote {
  std::string path;
  std::string message;  // why it was refused or shadowed
};

class PluginRegistry {
 public:
  // Scans the directories in search order for *.so files: reads their
  // manifests and loads those without one (or every one, see above).
  void discover(const std::vector<std::string>& plugin_dirs);
  // Loads one file; returns false (and records a note) when refused: a
  // group- or world-writable file, no entry point, or a descriptor adopt()
  // refuses.
  bool load(const std::string& path);
  // Registers what graspmap_plugin_info() returned, of any ABI the host
  // reads (told apart by its first field, abi_version), for a library
  // already in this process (what load() does after dlsym; also for fuzzers
  // and tests): checks it and each table's name/number against those loaded;
  // returns false (and records a note) when it adds nothing.
  bool adopt(const std::string& path, const void* descriptor);

  // Every table of every library found, in search order (opens them all).
  std::vector<std::reference_wrapper<const LoadedPlugin>> plugins() const;
  // The files found and whether each is open, in search order.
  std::vector<std::pair<std::string, bool>> files() const;
  const std::vector<PluginNote>& notes() const { return notes_; }
  const std::vector<std::string>& searched() const { return searched_; }

  // A metric by name or thesis number; throws with the list of known ones.
  const LoadedPlugin& metric(const std::string& name_or_id) const;
  // The reader for a source: by --reader name when given, else by prefix or
  // file extension; throws NoReaderFor (plugin_errors.hpp) when none takes it.
  const LoadedPlugin& reader_for(const std::string& source, const std::string& reader_name) const;
  // Exporters in search order, one per format (the first found of a format
  // wins); opens every exporter library.
  std::vector<const LoadedPlugin*> exporters() const;
  // The exporter of a format ("ply", "csv", ...); throws UnknownFormat.
  const LoadedPlugin& exporter(const std::string& format) const;

  // Checks one table (already in ABI 2 form) and its name/number against
  // those loaded; adds it, or records the note and returns false.
  bool add(LoadedPlugin p);
  // Records that `path` (or a table of it) was refused, and why.
  void refuse(const std::string& path, const std::string& why);

 private:
  struct PluginFile {
    std::string path;
    std::optional<std::vector<ManifestEntry>> manifest;  // none: opened when discovered
    bool open = false;
  };

  bool adopt_library(const std::string& path, const gm_plugin_library_info* info);
  // dlopen, the entry point, adopt(); load_file() adds the manifest's check.
  bool open_library(const std::string& path);
  bool load_file(size_t file) const;
  // Opens every library not yet open whose manifest has an entry `listed`
  // accepts; false when no library (open or not) lists one.
  bool open_listed(const std::function<bool(const ManifestEntry&)>& listed) const;
  void open_all() const;

  // Lookups open libraries: what they change is mutable. A deque, so that the
  // tables handed out stay where they are as more are added.
  mutable std::deque<LoadedPlugin> plugins_;
  mutable std::vector<PluginNote> notes_;
  mutable std::vector<PluginFile> files_;
  mutable size_t loading_file_ = 0;
  // The tables the library being loaded offered, as manifest lines.
  mutable std::vector<ManifestEntry> offered_;
  std::vector<std::string> searched_;
};

// Directory of the running executable.
std::string executable_dir();
// The default install directory of the plugins (relative to the executable).
std::string default_plugin_dir();

// Why a plugin file (folder = false) or folder may not be trusted: "" when
// fine or absent, else e.g. "the folder is world-writable (mode 0777); ...".
std::string writable_by_others(const std::string& path, bool folder);

}  // namespace graspmap
