// The host side of exporter plugins (plugin_abi.h, gm_exporter): builds
// the plain-C view of a finished run and the atomic file sink, and runs the
// exporters chosen by --formats.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "graspmap/io/atomic_file.hpp"
#include "graspmap/io/grasps_json.hpp"
#include "graspmap/io/map_ply.hpp"
#include "graspmap/plugin_host.hpp"

namespace graspmap {

// The exporters of a --formats list ("" or "all": every format found, in the
// order ply, ot, csv, png, html, others, json last). Throws for an unknown
// format naming those found.
std::vector<const LoadedPlugin*> select_exporters(const PluginRegistry& reg, const std::string& formats);

// Creates a folder and its parents; throws naming the one that failed.
void make_output_dirs(const std::string& path);

struct ExportedFile {
  std::string format, path;
};

// Files written by exporters, still under their temporary names. Destroyed
// without commit_all(), they are removed and the old files stay in place.
class PendingOutputs {
 public:
  PendingOutputs();
  ~PendingOutputs();
  void add(std::unique_ptr<io::AtomicFile> f, ExportedFile what);
  // fsync + rename every file, in the order written.
  void commit_all();
  const std::vector<ExportedFile>& files() const { return what_; }

 private:
  std::vector<std::unique_ptr<io::AtomicFile>> files_;
  std::vector<ExportedFile> what_;
};

// Runs each exporter on one metric's results. `doc` and `map` are the run as
// the built-in codecs see it; the view is built from them. The files stay
// pending until the caller commits them, after every exporter of every metric
// returned GM_OK; a failing exporter throws with its message.
// doc.s_write is filled with the seconds spent in the exporters before it.
void run_exporters(const std::vector<const LoadedPlugin*>& exporters, io::GraspsDocument& doc,
                   const io::MapPlyData& map, const std::vector<uint32_t>& grasp_map_index,
                   const std::string& dir, PendingOutputs& pending);

}  // namespace graspmap
