/* Test plugin: a descriptor of a future ABI. The host must refuse it, naming
 * both versions, and must not read anything past abi_version. */
#include "graspmap/plugin_abi.h"

static const gm_plugin_library_info kInfo = {GM_ABI_VERSION + 1u, "test-future-abi", "1.0.0", 0};

GM_PLUGIN_EXPORT const gm_plugin_library_info* graspmap_plugin_info(void) { return &kInfo; }
