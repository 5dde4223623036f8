// Command modules: a command whose libraries no other command uses
// (depthmap: assimp, Embree, TBB, draco; simulate: MuJoCo) runs in a module
// of this build, graspmap_cmd_NAME.so (graspmap/build_module.hpp), that the
// executable opens only when that command runs (docs/architecture.md,
// "Modules"). The executable parses the command line and hands the module the
// command's options struct (options.hpp) by pointer: an internal interface
// within one build, not the plugin ABI.
#pragma once

#include <string>

#include "graspmap/build_module.hpp"

extern "C" {
// Runs the command on its options (the command's struct in options.hpp) and
// returns the exit status; the module prints its own errors
// (command_errors.hpp), as its temporaries are its own.
GRASPMAP_MODULE_ENTRY int graspmap_command_run(const void* options);
}

namespace graspmap::app {

// Opens graspmap_cmd_NAME.so and runs it; throws one line when the module
// cannot be used (open_build_module).
int run_command_module(const std::string& name, const void* options);

}  // namespace graspmap::app
