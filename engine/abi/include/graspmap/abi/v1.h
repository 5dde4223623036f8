/* graspmap plugin ABI, version 1, frozen: the tables of an ABI 1 plugin as
 * they were, so that such a plugin's source still builds (include this
 * header instead of plugin_abi.h) and so that the host can read the
 * descriptors of ABI 1 plugins and adapt them to ABI 2 (engine/src/
 * plugin_abi_v1.cpp). What ABI 2 kept unchanged (parameters, probe terms,
 * the voxel sink, the run view, the output sink) is shared with it.
 *
 * An ABI 1 plugin is one metric, reader or exporter: its entry point
 * graspmap_plugin_info() returns a gm_plugin_info whose `api` points to a
 * gm_metric_api, gm_reader_api or gm_exporter_api, and every callback takes
 * its arguments one by one. Nothing here changes any more. */
#ifndef GRASPMAP_ABI_V1_H
#define GRASPMAP_ABI_V1_H

#include "graspmap/abi/common.h"
#include "graspmap/abi/exporter.h"
#include "graspmap/abi/metric.h"
#include "graspmap/abi/plugin.h"
#include "graspmap/abi/reader.h"

#ifdef __cplusplus
extern "C" {
#endif

#define GM_ABI_VERSION_1 1u
/* An ABI 1 plugin's source names GM_ABI_VERSION in its descriptor. */
#ifndef GM_ABI_VERSION
#define GM_ABI_VERSION GM_ABI_VERSION_1
#endif

typedef enum gm_plugin_kind {
  GM_KIND_METRIC = 1,
  GM_KIND_READER = 2,
  GM_KIND_EXPORTER = 3
} gm_plugin_kind;

/* Scores `count` candidates. `params` holds the effective values of the
 * metric's own parameters, in the order of gm_metric_api.params. `scratch`
 * holds at least 2*pairs doubles of writable memory owned by the calling
 * thread. Writes one score in [0,1] per candidate. */
typedef int (*gm_score_fn)(const double* params, const gm_metric_context* ctx,
                           const gm_probes* probes, size_t count, double* scores,
                           double* scratch, char* err, size_t err_len);

typedef struct gm_metric_api {
  uint32_t struct_size;          /* sizeof(gm_metric_api) */
  int32_t id;                    /* thesis number 1..7, or 0 */
  uint32_t needs;                /* GM_NEEDS_* */
  uint32_t param_count;
  const gm_param_info* params;
  gm_score_fn score;
  /* Read only where struct_size covers it: a table that ends at `score`
   * (GM_METRIC_API_MIN_SIZE) is a CPU-only metric. */
  uint32_t gpu_formula;          /* GM_GPU_*: the device formula `score` equals */
} gm_metric_api;

#define GM_METRIC_API_MIN_SIZE (offsetof(gm_metric_api, score) + sizeof(gm_score_fn))

typedef struct gm_reader_api {
  uint32_t struct_size;          /* sizeof(gm_reader_api) */
  const char* extensions;        /* comma separated, lower case, no dot: "bt,ot" */
  const char* prefixes;          /* comma separated source prefixes: "builtin:" */
  /* Reads `source` and sends its occupied voxels to `sink`. Unknown option
   * keys must be refused with an error. */
  int (*read)(const char* source, const gm_option* options, size_t option_count,
              const gm_voxel_sink* sink, char* err, size_t err_len);
} gm_reader_api;

typedef struct gm_exporter_api {
  uint32_t struct_size;       /* sizeof(gm_exporter_api) */
  const char* format;         /* what --formats names: "ply", "csv", ...; letters, digits, - _ */
  const char* files;          /* the files it writes, for humans: "map.ply" */
  /* Called once per metric of a run, from one thread. */
  int (*export_run)(const gm_run_view* run, const gm_output_sink* out, char* err, size_t err_len);
} gm_exporter_api;

typedef struct gm_plugin_info {
  uint32_t abi_version;          /* GM_ABI_VERSION_1 */
  uint32_t kind;                 /* gm_plugin_kind */
  const char* name;
  const char* version;
  const char* description;
  const void* api;               /* const gm_metric_api*, gm_reader_api* or gm_exporter_api* */
} gm_plugin_info;

typedef const gm_plugin_info* (*gm_plugin_info_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_ABI_V1_H */
