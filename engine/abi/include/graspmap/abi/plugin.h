/* The one entry point of a plugin library and the registration through
 * which it declares its metrics, readers and exporters (the shape of LLVM's
 * PassPlugin.h).
 *
 * A plugin is a shared object exporting one C function,
 *
 *     GM_PLUGIN_EXPORT const gm_plugin_library_info* graspmap_plugin_info(void);
 *
 * returning a static descriptor. The host reads `abi_version` before
 * anything else, then calls `register_plugin` once with its registrar; the
 * plugin calls add_metric / add_reader / add_exporter for each thing it
 * provides, any number of each. The host checks every table as it is added
 * and returns GM_ERROR for one it refuses (the others still count). */
#ifndef GRASPMAP_ABI_PLUGIN_H
#define GRASPMAP_ABI_PLUGIN_H

#include "graspmap/abi/common.h"
#include "graspmap/abi/exporter.h"
#include "graspmap/abi/metric.h"
#include "graspmap/abi/reader.h"

#ifdef __cplusplus
extern "C" {
#endif

#define GM_PLUGIN_ENTRY "graspmap_plugin_info"

/* The host's side of the registration, valid during register_plugin only. */
typedef struct gm_registrar {
  uint32_t struct_size;          /* sizeof(gm_registrar) of the host */
  void* host;
  int (*add_metric)(void* host, const gm_metric* metric);
  int (*add_reader)(void* host, const gm_reader* reader);
  int (*add_exporter)(void* host, const gm_exporter* exporter);
} gm_registrar;

/* Registers the library's tables; GM_ERROR refuses the whole library. */
typedef int (*gm_register_fn)(const gm_registrar* registrar);

typedef struct gm_plugin_library_info {
  uint32_t abi_version;          /* GM_ABI_VERSION; first in every version of this descriptor */
  const char* name;              /* the library's name, for messages */
  const char* version;           /* the library's version, shown for each table it registers */
  gm_register_fn register_plugin;
} gm_plugin_library_info;

typedef const gm_plugin_library_info* (*gm_plugin_library_info_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_ABI_PLUGIN_H */
