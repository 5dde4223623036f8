// Small helpers of the plugin host tests: the note the registry made for a
// path, a scoped change of the current directory (the host must never
// search it implicitly), and one registry of the built-in plugins per test
// binary.
#pragma once

#include <filesystem>
#include <string>
#include <system_error>

#include "graspmap/plugin_host.hpp"

namespace graspmap::test {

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

struct CwdGuard {
  std::filesystem::path saved = std::filesystem::current_path();
  explicit CwdGuard(const std::filesystem::path& to) { std::filesystem::current_path(to); }
  ~CwdGuard() {
    std::error_code ec;
    std::filesystem::current_path(saved, ec);
  }
};

}  // namespace graspmap::test
