/* graspmap plugin ABI, version 1.
 *
 * The one door between the engine and every metric or reader, built-in or not.
 * A plugin is a shared object exporting one C function:
 *
 *     GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void);
 *
 * which returns a pointer to a static, plain descriptor. The host checks
 * `abi_version` before it reads anything else and refuses a mismatch with a
 * message naming both versions. Errors never cross the boundary as C++
 * exceptions: callbacks return GM_OK or GM_ERROR and write one line into the
 * caller's buffer (Embree-style). All callbacks must be thread-safe: the host
 * calls `score` concurrently from every worker thread on disjoint batches.
 *
 * Only plain C types appear here, so a plugin can be written in C or C++ and
 * built out of tree against the installed package (find_package(graspmap)).
 */
#ifndef GRASPMAP_PLUGIN_ABI_H
#define GRASPMAP_PLUGIN_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define GM_ABI_VERSION 1u
#define GM_PLUGIN_ENTRY "graspmap_plugin_info"

#if defined(_WIN32)
#define GM_PLUGIN_EXPORT __declspec(dllexport)
#else
#define GM_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

enum { GM_OK = 0, GM_ERROR = 1 };

typedef enum gm_plugin_kind {
  GM_KIND_METRIC = 1,
  GM_KIND_READER = 2
} gm_plugin_kind;

/* ---- parameters ------------------------------------------------------- */

/* Flags of a parameter's valid range. */
enum {
  GM_PARAM_HAS_MIN = 1u << 0,
  GM_PARAM_MIN_EXCLUSIVE = 1u << 1,
  GM_PARAM_HAS_MAX = 1u << 2,
  GM_PARAM_MAX_EXCLUSIVE = 1u << 3,
  GM_PARAM_INTEGER = 1u << 4
};

typedef struct gm_param_info {
  const char* name;   /* one flat namespace across all metrics (spec 6) */
  double default_value;
  double min_value;   /* used when GM_PARAM_HAS_MIN */
  double max_value;   /* used when GM_PARAM_HAS_MAX */
  uint32_t flags;
  const char* help;
} gm_param_info;

/* ---- metric plugins ----------------------------------------------------- */

/* What a metric needs computed; the engine computes nothing else. */
enum {
  GM_NEEDS_REGION = 1u << 0,  /* region_total, region_occupied          */
  GM_NEEDS_BODY = 1u << 1,    /* collisions                               */
  GM_NEEDS_RAYS = 1u << 2,    /* jaw rays: hit flags and depths           */
  GM_NEEDS_NORMALS = 1u << 3  /* contact angles of hits (implies RAYS)    */
};

/* One jaw ray's result. Rays are stored in ray order: pair p = b*nz + c
 * (b the depth cell, c the thickness cell), left ray at 2p, right at 2p+1. */
typedef struct gm_ray {
  double depth;      /* distance from the ray start to the hit, [0, W]; 0 on a miss */
  double angle_deg;  /* contact angle phi in degrees when has_normal, else 0 */
  uint8_t hit;       /* 1 when the ray hit an occupied cell */
  uint8_t has_normal;/* 1 when the hit cell is a surface voxel */
  uint8_t reserved[6];
} gm_ray;

/* The probe terms of one candidate (spec section 5). */
typedef struct gm_probes {
  uint32_t region_total;
  uint32_t region_occupied;
  uint32_t collisions;
  uint32_t rays;            /* 2P when rays were computed, else 0 */
  uint32_t hits;
  uint32_t hits_left;
  uint32_t hits_right;
  uint32_t hits_with_normal;
  const gm_ray* ray;        /* `rays` entries in ray order, or NULL */
} gm_probes;

/* Geometry every metric may use. */
typedef struct gm_metric_context {
  double leaf;        /* h, metres */
  double width;       /* W */
  double depth;       /* D */
  double thickness;   /* T */
  uint32_t pairs;     /* P = ny * nz */
  uint32_t ny, nz;
} gm_metric_context;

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
} gm_metric_api;

/* ---- reader plugins ----------------------------------------------------- */

/* The reader hands occupied voxels to the host as axis-aligned boxes of whole
 * voxels (a pruned octree leaf is one cube, a voxel row one box). Indices are
 * the spec's voxel indices (OctoMap key minus 32768). */
typedef struct gm_voxel_sink {
  void* host;
  /* Must be called once, before any box. */
  int (*set_resolution)(void* host, double leaf);
  int (*add_box)(void* host, const int32_t min_index[3], const uint32_t size[3]);
  /* Optional provenance for outputs (may be NULL-safe no-op). */
  void (*set_info)(void* host, const char* key, const char* value);
} gm_voxel_sink;

/* One reader option, "key=value", as given on the command line. */
typedef struct gm_option {
  const char* key;
  const char* value;
} gm_option;

typedef struct gm_reader_api {
  uint32_t struct_size;          /* sizeof(gm_reader_api) */
  const char* extensions;        /* comma separated, lower case, no dot: "bt,ot" */
  const char* prefixes;          /* comma separated source prefixes: "builtin:" */
  /* Reads `source` and sends its occupied voxels to `sink`. Unknown option
   * keys must be refused with an error. */
  int (*read)(const char* source, const gm_option* options, size_t option_count,
              const gm_voxel_sink* sink, char* err, size_t err_len);
} gm_reader_api;

/* ---- the descriptor ------------------------------------------------------ */

typedef struct gm_plugin_info {
  uint32_t abi_version;          /* GM_ABI_VERSION */
  uint32_t kind;                 /* gm_plugin_kind */
  const char* name;
  const char* version;
  const char* description;
  const void* api;               /* const gm_metric_api* or const gm_reader_api* */
} gm_plugin_info;

typedef const gm_plugin_info* (*gm_plugin_info_fn)(void);

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_PLUGIN_ABI_H */
