// Which build a module belongs to (graspmap/build_module.hpp).
#include "graspmap/build_module.hpp"

extern "C" const char* graspmap_module_build_id(void) { return GRASPMAP_MODULE_BUILD_ID; }
