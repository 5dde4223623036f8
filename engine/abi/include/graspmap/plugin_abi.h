/* graspmap plugin ABI, version 1.
 *
 * The one door between the engine and every metric, reader or exporter,
 * built-in or not.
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
  GM_KIND_READER = 2,
  GM_KIND_EXPORTER = 3   /* added within ABI 1: older plugins are unaffected */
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
  double angle_deg;  /* contact angle phi in degrees when has_normal and a metric of the run needs GM_NEEDS_NORMALS, else 0 */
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

/* GPU implementations (--backend cuda). A plugin is a host shared object,
 * so it cannot hand the engine device code; instead it may declare that its
 * score is, exactly, one of the device formulas of graspmap/scoring.h
 * (gm_thesis_score), with its parameters in that formula's order. The cuda
 * backend then evaluates that formula on the GPU; with GM_GPU_NONE (or a
 * table from before this field) the metric is CPU-only: the GPU's probes
 * are copied back and `score` runs on the host, and the run says so. */
enum {
  GM_GPU_NONE = 0,
  GM_GPU_THESIS_M1 = 1, GM_GPU_THESIS_M2, GM_GPU_THESIS_M3, GM_GPU_THESIS_M4,
  GM_GPU_THESIS_M5, GM_GPU_THESIS_M6, GM_GPU_THESIS_M7
};

typedef struct gm_metric_api {
  uint32_t struct_size;          /* sizeof(gm_metric_api) */
  int32_t id;                    /* thesis number 1..7, or 0 */
  uint32_t needs;                /* GM_NEEDS_* */
  uint32_t param_count;
  const gm_param_info* params;
  gm_score_fn score;
  /* Added within ABI 1: read only when struct_size covers it, so a table
   * that ends at `score` (GM_METRIC_API_MIN_SIZE) is still accepted. */
  uint32_t gpu_formula;          /* GM_GPU_*: the device formula `score` equals */
} gm_metric_api;

#define GM_METRIC_API_MIN_SIZE (offsetof(gm_metric_api, score) + sizeof(gm_score_fn))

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
  /* Optional: a label for one occupied voxel (the mesh reader sends each
   * shell voxel's OBJ material name). Labels travel with the voxels into the
   * outputs (map.ply's `material` property, grasps.json). A voxel labelled
   * twice keeps the first label. NULL where the host keeps no labels: check
   * before calling. */
  int (*add_label)(void* host, const int32_t index[3], const char* label);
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

/* ---- exporter plugins --------------------------------------------------- */

/* An exporter turns a finished run into files (map.ply, grasps.csv, map.png,
 * ...). It sees the run as a plain, read-only view (gm_run_view) that is
 * valid only during the call, and it writes every file through the host's
 * gm_output_sink: the host puts the bytes in a temporary file in the output
 * folder and, only after `export_run` returned GM_OK, fsyncs and renames each
 * one onto its name. A failed or interrupted export therefore leaves every
 * earlier file (or none) in place: exporters never open output paths. */

typedef struct gm_named_value {
  const char* name;
  double value;
} gm_named_value;

typedef struct gm_box3 {
  double min[3], max[3];      /* in the gripper frame (x closing, y approach, z binormal) */
} gm_box3;

/* One of the best grasps (outputs.md, grasps.json). */
typedef struct gm_grasp_view {
  uint32_t rank;              /* 1-based */
  uint32_t map_index;         /* index of its voxel in the view's voxel arrays */
  double score;
  int32_t voxel[3];
  double position[3];         /* the candidate origin, metres */
  double approach[3];         /* frame y */
  double closing[3];          /* frame x */
  double binormal[3];         /* frame z */
  double quaternion_wxyz[4];  /* w >= 0 */
  uint32_t roll_index;
  double roll_deg;
  gm_probes terms;            /* ray == NULL; the terms of gm_run_view.terms_computed */
} gm_grasp_view;

typedef struct gm_run_view {
  uint32_t struct_size;       /* sizeof(gm_run_view) of the host; later fields may follow */
  /* engine and run provenance */
  const char* engine_version;
  const char* backend;        /* "cpu", "reference", ... */
  int32_t threads;
  size_t command_count;
  const char* const* command; /* argv, command[0] == "graspmap" */
  const char* input_sha256;
  double seconds_load, seconds_prepare, seconds_score, seconds_write;
  /* target */
  const char* source;         /* path or builtin:name */
  const char* reader;
  double leaf;                /* h, metres */
  uint64_t occupied_voxels;
  uint64_t surface_voxels;    /* of the whole target (the map may hold fewer: --roi) */
  /* normals */
  const char* normal_estimator;
  size_t normal_param_count;
  const gm_named_value* normal_params;
  /* gripper */
  const char* gripper_name;
  const char* gripper_source; /* "preset" or a file */
  double gripper_width, gripper_depth, gripper_thickness;
  size_t gripper_body_count;
  const gm_box3* gripper_body;
  /* metric */
  const char* metric_name;
  int32_t metric_id;
  size_t metric_param_count;
  const gm_named_value* metric_params; /* effective values, in declaration order */
  /* sweep settings */
  uint32_t rolls;             /* R; roll k is k*180/R degrees */
  double standoff;
  double nms_radius;
  uint32_t top_k;
  uint64_t candidates_evaluated;
  /* the map: one entry per scored surface voxel, in the spec's voxel order */
  size_t voxel_count;
  const int32_t* voxels;      /* 3 per voxel: i, j, k */
  const double* normals;      /* 3 per voxel: unit inward normal */
  const double* value;        /* map value: max over rolls */
  const uint8_t* best_roll;   /* lowest roll reaching the map value */
  const double* roll_scores;  /* voxel_count * rolls, voxel v roll k at v*rolls + k */
  /* the best grasps, by rank */
  size_t grasp_count;
  const gm_grasp_view* grasps;
  /* every setting above as machine-readable key=value strings, in a fixed
   * order (the map.ply header comments) */
  size_t property_count;
  const gm_option* properties;
  /* where the files go (informational: write through the sink) */
  const char* output_folder;
  /* per-voxel labels (reader labels such as OBJ material names); present
   * when struct_size covers them. voxel_label[v] indexes label_names, or is
   * GM_NO_LABEL; NULL with label_count 0 when the target has no labels. */
  size_t label_count;
  const char* const* label_names;
  const uint32_t* voxel_label;
  /* the occupancy grid the run used (present when struct_size covers them):
   * its layout ("dense" or "sparse", docs/architecture.md), its bytes, each
   * layout's estimate at its peak (grid and surface mask) and the memory
   * budget the choice was made against (0: unknown) */
  const char* grid_layout;
  uint64_t grid_bytes;
  uint64_t grid_dense_need_bytes;
  uint64_t grid_sparse_need_bytes;
  uint64_t memory_budget_bytes;
  /* which probe terms of the grasps the run computed, GM_TERM_* bits (present
   * when struct_size covers it; a host without it does not say: read its view
   * as GM_TERMS_ALL). A term whose bit is clear was not computed, and its
   * field in gm_grasp_view.terms is 0 without meaning: leave it out of the
   * output rather than writing that 0 (outputs.md). */
  uint32_t terms_computed;
} gm_run_view;

#define GM_NO_LABEL 0xffffffffu

/* The bits of gm_run_view.terms_computed, one per term of gm_probes in field
 * order. The engine computes the region terms always, `collisions` when a
 * selected metric needs GM_NEEDS_BODY, and the five ray terms when one needs
 * GM_NEEDS_RAYS or GM_NEEDS_NORMALS (the union over a run's metrics, so every
 * metric of a multi-metric run gets the same set). */
enum {
  GM_TERM_REGION_TOTAL = 1u << 0,
  GM_TERM_REGION_OCCUPIED = 1u << 1,
  GM_TERM_COLLISIONS = 1u << 2,
  GM_TERM_RAYS = 1u << 3,
  GM_TERM_HITS = 1u << 4,
  GM_TERM_HITS_LEFT = 1u << 5,
  GM_TERM_HITS_RIGHT = 1u << 6,
  GM_TERM_HITS_WITH_NORMAL = 1u << 7,
  GM_TERMS_ALL = 0xffu
};

/* The host's file writer. `name` is a plain file name (no '/', not "." or
 * ".."): the file lands in the output folder. open returns a handle >= 0, or
 * -1 with the reason in err. Nothing is visible under `name` until the export
 * returned GM_OK; on GM_ERROR every file of the call is discarded. */
typedef struct gm_output_sink {
  void* host;
  int (*open)(void* host, const char* name, char* err, size_t err_len);
  int (*write)(void* host, int file, const void* data, size_t size, char* err, size_t err_len);
} gm_output_sink;

typedef struct gm_exporter_api {
  uint32_t struct_size;       /* sizeof(gm_exporter_api) */
  const char* format;         /* what --formats names: "ply", "csv", ...; letters, digits, - _ */
  const char* files;          /* the files it writes, for humans: "map.ply" */
  /* Called once per metric of a run, from one thread. */
  int (*export_run)(const gm_run_view* run, const gm_output_sink* out, char* err, size_t err_len);
} gm_exporter_api;

/* ---- the descriptor ------------------------------------------------------ */

typedef struct gm_plugin_info {
  uint32_t abi_version;          /* GM_ABI_VERSION */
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

#endif /* GRASPMAP_PLUGIN_ABI_H */
