// Modules of this build: shared libraries in <exe>/../lib/graspmap/modules
// (the build tree mirrors the install tree) that the executable opens with
// dlopen only when it needs them, so that a run does not map and relocate
// libraries it never calls (docs/architecture.md, "Modules"): the command
// modules (apps/graspmap/command_module.hpp) and MPI's (graspmap_mpi.so,
// graspmap/backends/mpi/ranks.hpp).
//
// An internal interface within one build, not the plugin ABI
// (docs/plugin-abi.md): C++ types cross it, so a module is used only by the
// build it belongs to, which its graspmap_module_build_id() says.
#pragma once

#include <string>

#define GRASPMAP_MODULE_ENTRY __attribute__((visibility("default")))

extern "C" {
// The build a module was compiled in (GRASPMAP_MODULE_BUILD_ID: the version,
// the compiler and the hashes of the headers whose types cross).
GRASPMAP_MODULE_ENTRY const char* graspmap_module_build_id(void);
}

namespace graspmap {

// Opens the module FILE of this build and returns its `entry` symbol; throws
// one line, "WHAT runs in the module PATH, which ...; what to do", when the
// module is missing, writable by others, not a module, of another build or
// without `entry`. Never closed: its static objects live until exit.
void* open_build_module(const std::string& file, const std::string& what, const char* entry);

}  // namespace graspmap
