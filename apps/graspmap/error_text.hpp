// The one line a refusal prints: the engine's typed errors worded in the
// command line's terms (the flags that change the outcome).
#pragma once

#include <exception>
#include <string>

namespace graspmap::app {

// The line after "graspmap: error: " for any exception that reached a command.
std::string error_line(const std::exception& e);

// The line for a std::bad_alloc that reached a command (every rank's).
const char* out_of_memory_line();

}  // namespace graspmap::app
