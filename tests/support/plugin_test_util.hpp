// Small helpers of the plugin host tests: the note the registry made for a
// path, a scoped change of the current directory (the host must never
// search it implicitly), one registry of the built-in plugins per test
// binary, and calls of a loaded reader or metric as the engine makes them.
#pragma once

#include <stdlib.h>

#include <filesystem>
#include <optional>
#include <string>
#include <system_error>

#include "graspmap/plugin_host.hpp"

namespace graspmap::test {

// GRASPMAP_PLUGIN_PATH unset for a scope, so that only the folders a test
// names (and the default ones) are searched; restored after it.
struct NoPluginPath {
  std::optional<std::string> saved;
  NoPluginPath() {
    if (const char* v = getenv("GRASPMAP_PLUGIN_PATH")) saved = v;
    unsetenv("GRASPMAP_PLUGIN_PATH");
  }
  ~NoPluginPath() {
    if (saved) setenv("GRASPMAP_PLUGIN_PATH", saved->c_str(), 1);
  }
};

inline const PluginNote* note_for(const PluginRegistry& reg, const std::string& path) {
  for (const PluginNote& n : reg.notes())
    if (n.path == path) return &n;
  return nullptr;
}

// The registry of the plugins found in the default folders (the built-in
// ones), discovered once per test binary.
inline PluginRegistry& builtin_registry() {
  static PluginRegistry reg = [] {
    PluginRegistry r;
    r.discover({});
    return r;
  }();
  return reg;
}

inline int read_with(const LoadedPlugin& p, const char* source, const gm_option* options, size_t option_count,
                     const gm_voxel_sink* sink, char* err, size_t err_len) {
  return p.read({sizeof(gm_read_args), source, options, option_count, sink, err, err_len});
}

inline int score_with(const LoadedPlugin& p, const double* params, const gm_metric_context* ctx,
                      const gm_probes* probes, size_t count, double* scores, double* scratch, char* err,
                      size_t err_len) {
  return p.score({sizeof(gm_score_args), params, ctx, probes, count, scores, scratch, err, err_len, nullptr, nullptr});
}

struct CwdGuard {
  std::filesystem::path saved = std::filesystem::current_path();
  explicit CwdGuard(const std::filesystem::path& to) { std::filesystem::current_path(to); }
  ~CwdGuard() {
    std::error_code ec;
    std::filesystem::current_path(saved, ec);
  }
};

}  // namespace graspmap::test
