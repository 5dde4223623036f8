// On-demand command modules: a command whose libraries no other command uses
// (depthmap: assimp, Embree, TBB, draco) lives in a shared library,
// lib/graspmap/modules/graspmap_cmd_NAME.so beside the plugins' folder, that
// the executable opens only when that command runs, so that every other run
// does not map and relocate those libraries at start-up
// (docs/architecture.md, "Command modules").
//
// This is an internal interface within one build, not the plugin ABI
// (docs/plugin-abi.md): the options cross as the C++ struct the executable
// parsed, by pointer, so a module is run only by the executable of the same
// build, which graspmap_command_build_id() checks before anything else.
#pragma once

#include <string>

#define GRASPMAP_COMMAND_ENTRY __attribute__((visibility("default")))

extern "C" {
// The build the module was compiled in (GRASPMAP_COMMAND_BUILD_ID:
// version, compiler and the hash of the options' header).
GRASPMAP_COMMAND_ENTRY const char* graspmap_command_build_id(void);
// Runs the command on its options (the command's struct in options.hpp) and
// returns the exit status; the module prints its own errors
// (command_errors.hpp), as its temporaries are its own.
GRASPMAP_COMMAND_ENTRY int graspmap_command_run(const void* options);
}

namespace graspmap::app {

// Opens graspmap_cmd_NAME.so, checks its build and runs it; throws one line
// when the module is missing, writable by others or of another build.
int run_command_module(const std::string& name, const void* options);

}  // namespace graspmap::app
