// Which build a command module belongs to (command_module.hpp).
#include "command_module.hpp"

extern "C" const char* graspmap_command_build_id(void) { return GRASPMAP_COMMAND_BUILD_ID; }
