// The command line's target flags: the reader flags (docs/readers.md) and the
// layout flags; graspmap/plan/target_sources.hpp reads what they ask for.
#pragma once

#include <cstdint>
#include <string>

#include "options.hpp"

namespace CLI {
class App;
}

namespace graspmap::app {

// --voxels, --units, --scale, --transform, --register, --reader-option.
void add_reader_flags(CLI::App* c, RunOptions& o);

// --layout auto|dense|sparse and --max-memory BYTES (grid_layout.hpp):
// everywhere a target is prepared.
void add_layout_flags(CLI::App* c, std::string& layout, uint64_t& max_memory);

}  // namespace graspmap::app
