#include "plugin_notes.hpp"

#include <cstdio>

namespace graspmap::app {

void print_plugin_note(const PluginNote& n) {
  std::fprintf(stderr, "graspmap: warning: plugin %s: %s\n", n.path.c_str(), n.message.c_str());
}

void report_plugin_notes(const PluginRegistry& reg, bool quiet) {
  if (quiet) return;
  for (const PluginNote& n : reg.notes()) print_plugin_note(n);
}

}  // namespace graspmap::app
