// Small helpers of the plugin host tests: the note the registry made for a
// path, and a scoped change of the current directory (the host must never
// search it implicitly).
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

struct CwdGuard {
  std::filesystem::path saved = std::filesystem::current_path();
  explicit CwdGuard(const std::filesystem::path& to) { std::filesystem::current_path(to); }
  ~CwdGuard() {
    std::error_code ec;
    std::filesystem::current_path(saved, ec);
  }
};

}  // namespace graspmap::test
