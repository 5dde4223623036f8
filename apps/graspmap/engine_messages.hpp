// The line a user sees for an error, naming the command-line flag where the
// engine's error came from one (plugin_errors.hpp); every other error's own
// text as it is.
#pragma once

#include <exception>
#include <string>

namespace graspmap::app {

std::string error_line(const std::exception& e);

}  // namespace graspmap::app
