// What the command says of a plugin it refused (one line each on stderr).
#pragma once

#include "graspmap/plugin_host.hpp"

namespace graspmap::app {

// One refused plugin: its file and why.
void print_plugin_note(const PluginNote& n);

// Every refusal of a registry's discovery, unless quiet.
void report_plugin_notes(const PluginRegistry& reg, bool quiet);

}  // namespace graspmap::app
