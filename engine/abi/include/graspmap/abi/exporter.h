/* Exporter plugins: a finished run (a read-only view) in, files out
 * through the host's sink. */
#ifndef GRASPMAP_ABI_EXPORTER_H
#define GRASPMAP_ABI_EXPORTER_H

#include "graspmap/abi/common.h"
#include "graspmap/abi/metric.h"

#ifdef __cplusplus
extern "C" {
#endif

/* An exporter turns a finished run into files (map.ply, grasps.csv, map.png,
 * ...). It sees the run as a plain, read-only view (gm_run_view) that is
 * valid only during the call, and it writes every file through the host's
 * gm_output_sink: the host puts the bytes in a temporary file in the output
 * folder and, only after `export_run` returned GM_OK, fsyncs and renames each
 * one onto its name. A failed or interrupted export therefore leaves every
 * earlier file (or none) in place: exporters never open output paths. */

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

/* The target's occupied voxels as a rigid body (grasps.json's
 * target.mass_properties): m^3, kg, kg/m^3, metres; the inertia tensor about
 * the centre of mass row-major in kg m^2, its principal moments ascending
 * and their unit axes, 3 numbers each. */
typedef struct gm_mass_properties {
  double volume, mass, density;
  double centre_of_mass[3];
  double inertia[9];
  double principal_moments[3];
  double principal_axes[9];
} gm_mass_properties;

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
  /* fragile zones (present when struct_size covers them; NULL in a run
   * without them, which must then say nothing of fragility): voxel_fragile[v]
   * is 1 for a fragile map voxel, grasp_fragile[g] 1 for a grasp whose region
   * or body holds a fragile voxel (scored 0 under every metric). */
  const uint8_t* voxel_fragile;
  const uint8_t* grasp_fragile;
  /* the target's mass properties and, per grasp, the distance in metres from
   * its centre of mass to the grasp's closing line (present when struct_size
   * covers them; NULL when the host has none) */
  const gm_mass_properties* mass_properties;
  const double* grasp_com_distance; /* grasp_count entries */
  /* calibrated success probabilities (plan --calibration, docs/outputs.md;
   * present when struct_size covers them): p_success[v] of voxel v's map
   * value, grasp_p_success[g] of grasp g's score, both looked up in the
   * step function of the run's metric and gripper. NULL when the run was
   * not calibrated: write no p_success then. */
  const double* p_success;
  const double* grasp_p_success;
  /* --depths (present when struct_size covers them; NULL with depth_count 0
   * in a run at one standoff, which must then write none of them): the
   * standoffs every candidate was scored at, in metres in the order given;
   * voxel_best_depth[v] the standoff of voxel v's map value, grasp_standoff[g]
   * the one grasp g is posed at. */
  size_t depth_count;
  const double* depths;
  const double* voxel_best_depth;
  const double* grasp_standoff;
  /* the approach corridor (plan --approach-clearance; present when
   * struct_size covers them): the clearance in metres, 0 when no corridor
   * was checked (then nothing below is set and nothing may be said of
   * corridors); the candidates whose corridor holds an occupied voxel
   * (scored 0 under every metric); per grasp, its corridor count. */
  double approach_clearance;
  uint64_t corridor_candidates_failed;
  const uint32_t* grasp_corridor_collisions;
  /* the candidate filters (plan --approach-cone, --reach; present when
   * struct_size covers them): a filter not given has its has_ flag 0. The
   * candidates (voxel x roll) each removed before scoring, and those
   * removed by either (absent from the map, never scored). */
  int32_t has_approach_cone;
  double approach_cone_axis[3];
  double approach_cone_deg;
  uint64_t approach_cone_filtered;
  int32_t has_reach;
  double reach_centre[3];
  double reach_radius;
  uint64_t reach_filtered;
  uint64_t candidates_filtered;
  /* 1 when the grasps are the steps of a re-grasp route, in route order
   * (graspmap route), rather than the best grasps: the png exporter then
   * draws route.png, the steps joined (present when struct_size covers it). */
  int32_t grasps_are_route;
  /* the metric's own terms (gm_metric.term_names; present when struct_size
   * covers them): grasp g's term t is grasp_metric_terms[g * metric_term_count
   * + t], NaN where it was not computed (leave it out then). 0 and NULL for a
   * metric without terms. */
  uint32_t metric_term_count;
  const char* const* metric_term_names;
  const double* grasp_metric_terms;
  /* per map voxel and roll (voxel_count * rolls, voxel v roll k at v*rolls
   * + k), 1 where the approach corridor held an occupied voxel and the
   * score was set to 0 (present when struct_size covers it; NULL when no
   * corridor was checked) */
  const uint8_t* voxel_corridor_failed;
  /* the surface voxels a candidate filter removed, never scored and not in
   * the map's arrays above (present when struct_size covers them; 0 and
   * NULL without filters): 3 ints and 3 normal components each, in voxel
   * order, and the filters that removed each (GM_FILTERED_BY_* bits) */
  size_t filtered_voxel_count;
  const int32_t* filtered_voxels;
  const double* filtered_normals;
  const uint8_t* filtered_by;
} gm_run_view;

#define GM_NO_LABEL 0xffffffffu
#define GM_FILTERED_BY_CONE 1u
#define GM_FILTERED_BY_REACH 2u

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

/* The arguments of one export call. */
typedef struct gm_export_args {
  uint32_t struct_size;          /* sizeof(gm_export_args) of the host */
  const gm_run_view* run;
  const gm_output_sink* out;
  char* err;
  size_t err_len;
} gm_export_args;

/* Called once per metric of a run, from one thread. */
typedef int (*gm_exporter_export_fn)(const gm_export_args* args);

/* One exporter, registered with gm_registrar.add_exporter (static storage). */
typedef struct gm_exporter {
  uint32_t struct_size;          /* sizeof(gm_exporter) */
  const char* name;
  const char* description;
  const char* format;            /* what --formats names: "ply", "csv", ...; letters, digits, - _ */
  const char* files;             /* the files it writes, for humans: "map.ply" */
  gm_exporter_export_fn export_run;
} gm_exporter;

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_ABI_EXPORTER_H */
