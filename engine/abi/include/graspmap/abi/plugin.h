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

/* The manifest (optional): one line per table the library registers, kept in
 * an ELF section the host reads from the file without loading it, so that a
 * run opens only the libraries of the names it uses (PCL, VTK or assimp come
 * in with a reader's library). A library without one is loaded whenever the
 * plugins are discovered, and so is every library while any two manifests, or
 * a manifest and such a library, could name the same table. The host refuses
 * a library whose tables differ from its manifest. Use once per library:
 *
 *     GM_PLUGIN_MANIFEST(GM_MANIFEST_METRIC("my-metric", 0) GM_MANIFEST_READER("r", "xyz", ""));
 *
 * the arguments are string literals (ID a number), as in the tables. */
#define GM_PLUGIN_MANIFEST_SECTION ".graspmap_manifest"
#define GM_MANIFEST_METRIC(NAME, ID) "metric\t" NAME "\t" #ID "\n"
#define GM_MANIFEST_READER(NAME, EXTENSIONS, PREFIXES) "reader\t" NAME "\t" EXTENSIONS "\t" PREFIXES "\n"
#define GM_MANIFEST_EXPORTER(NAME, FORMAT) "exporter\t" NAME "\t" FORMAT "\n"
#if defined(__GNUC__) || defined(__clang__)
#define GM_PLUGIN_MANIFEST(TEXT) \
  __attribute__((used, section(GM_PLUGIN_MANIFEST_SECTION))) static const char gm_plugin_manifest[] = TEXT
#else
#define GM_PLUGIN_MANIFEST(TEXT) static const char gm_plugin_manifest_unused = 0
#endif

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_ABI_PLUGIN_H */
