/* Test plugin: a perfectly loadable shared object that is not a graspmap
 * plugin (no graspmap_plugin_info entry point). */
#include "graspmap/plugin_abi.h"

GM_PLUGIN_EXPORT int not_a_graspmap_plugin(void) { return 42; }
