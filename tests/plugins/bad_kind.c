/* Test plugin: a descriptor of an unknown kind (99). */
#include "graspmap/abi/v1.h" /* an ABI 1 plugin: the host adapts it */

static const int kApi = 0; /* never read: the kind is checked first */
static const gm_plugin_info kInfo = {GM_ABI_VERSION, 99u, "test-kind-99", "1.0.0",
                                     "neither a metric nor a reader", &kApi};

GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
