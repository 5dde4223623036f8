// How a command's failure reaches the user (docs/outputs.md): an interrupt
// exits 3 and any other error 1, each with one line on stderr once the
// pending temporaries are removed, so that no half-written output stays.
// The executable and every command module (command_module.hpp) end their
// commands through it.
#pragma once

#include <functional>

namespace graspmap::app {

// Runs the command and returns its status; what it throws becomes the exit
// status and its line, printed only where speaks() says so (under mpirun,
// one rank says it).
int run_reporting_failures(const std::function<int()>& command, const std::function<bool()>& speaks);

}  // namespace graspmap::app
