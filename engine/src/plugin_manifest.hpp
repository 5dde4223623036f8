// The host's reading of plugin manifests (GM_PLUGIN_MANIFEST, graspmap/abi/plugin.h):
// what a library registers, known before it is loaded.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "graspmap/plugin_host.hpp"

namespace graspmap::plugin_detail {

// The manifest of the shared object at `path`, sorted; nullopt when it has
// none, or one this host cannot read (the library is then loaded to learn
// what it registers).
std::optional<std::vector<ManifestEntry>> read_manifest(const std::string& path);
// The lines of a manifest section; nullopt when any line is malformed.
std::optional<std::vector<ManifestEntry>> parse_manifest(const std::string& text);

// A loaded table as its manifest line would describe it.
ManifestEntry manifest_entry(const LoadedPlugin& p);
// Whether a library's tables (as entries, any order) are its sorted manifest.
bool same_manifest(std::vector<ManifestEntry> registered, const std::vector<ManifestEntry>& listed);
// Whether two entries could answer one lookup: the same name, metric
// number, format or extension, or one prefix beginning another.
bool manifests_overlap(const std::vector<const ManifestEntry*>& entries);

}  // namespace graspmap::plugin_detail
