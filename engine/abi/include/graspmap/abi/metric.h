/* Metric plugins: what the engine measures per candidate (the probe terms)
 * and the table through which a metric scores them. */
#ifndef GRASPMAP_ABI_METRIC_H
#define GRASPMAP_ABI_METRIC_H

#include "graspmap/abi/common.h"

#ifdef __cplusplus
extern "C" {
#endif

/* What a metric needs computed; the engine computes nothing else. */
enum {
  GM_NEEDS_REGION = 1u << 0,  /* region_total, region_occupied          */
  GM_NEEDS_BODY = 1u << 1,    /* collisions                               */
  GM_NEEDS_RAYS = 1u << 2,    /* jaw rays: hit flags and depths           */
  GM_NEEDS_NORMALS = 1u << 3, /* contact angles of hits (implies RAYS)    */
  GM_NEEDS_CONTACTS = 1u << 4  /* gm_score_args.contacts: each candidate's frame and the
                                  hit voxels' centres and normals (implies RAYS) */
};

/* One jaw ray's result. Rays are stored in ray order: pair p = b*nz + c
 * (b the depth cell, c the thickness cell), left ray at 2p, right at 2p+1. */
typedef struct gm_ray {
  double depth;      /* distance from the ray start to the hit, [0, W]; 0 on a miss */
  double angle_deg;  /* contact angle phi in degrees when has_normal and a metric of the run needs GM_NEEDS_NORMALS, else 0 */
  uint8_t hit;       /* 1 when the ray hit an occupied cell */
  uint8_t has_normal;/* 1 when the hit cell is a surface voxel */
  uint8_t reserved[2];
  uint32_t surface_index; /* when has_normal: the hit cell's index among the surface voxels
                             (gm_contact_geometry), else 0 */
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

/* GPU implementations (--backend cuda). A plugin is a host shared object,
 * so it cannot hand the engine device code; instead it may declare that its
 * score is, exactly, one of the device formulas of graspmap/scoring.h
 * (gm_thesis_score), with its parameters in that formula's order. The cuda
 * backend then evaluates that formula on the GPU; with GM_GPU_NONE the
 * metric is CPU-only: the GPU's probes are copied back and `score` runs on
 * the host, and the run says so. */
enum {
  GM_GPU_NONE = 0,
  GM_GPU_THESIS_M1 = 1, GM_GPU_THESIS_M2, GM_GPU_THESIS_M3, GM_GPU_THESIS_M4,
  GM_GPU_THESIS_M5, GM_GPU_THESIS_M6, GM_GPU_THESIS_M7
};

/* A candidate's frame (spec section 3) in the target's coordinates, metres:
 * its origin, x the closing axis, y the approach, z the binormal. */
typedef struct gm_frame {
  double origin[3];
  double x[3], y[3], z[3];
} gm_frame;

/* What a metric of GM_NEEDS_CONTACTS reads beside the probe terms: where its
 * candidates stand and where their jaw rays touched. A ray with has_normal
 * hit surface voxel r.surface_index, whose lattice index is
 * surface_voxels[3*r.surface_index ..] (its centre (index + 0.5) * leaf on
 * each axis) and whose unit normal, pointing into the target, is
 * surface_normals[3*r.surface_index ..]. */
typedef struct gm_contact_geometry {
  uint32_t struct_size;            /* sizeof(gm_contact_geometry) of the host */
  const gm_frame* frames;          /* gm_score_args.count frames, candidate order */
  const int32_t* surface_voxels;   /* 3 per surface voxel: i, j, k */
  const double* surface_normals;   /* 3 per surface voxel */
  uint64_t surface_count;
  double centre_of_mass[3];        /* metres; the target's occupied voxels as a rigid body */
  double radius_of_gyration;       /* metres, sqrt(trace(inertia) / (2 mass)); 0 when the host has none */
} gm_contact_geometry;

/* The arguments of one score call (set by the host; a plugin reads a field
 * appended later only where struct_size covers it). */
typedef struct gm_score_args {
  uint32_t struct_size;          /* sizeof(gm_score_args) of the host */
  const double* params;          /* the metric's parameter values, in the order of gm_metric.params */
  const gm_metric_context* ctx;
  const gm_probes* probes;       /* `count` candidates */
  size_t count;
  double* scores;                /* out: one score in [0,1] per candidate */
  double* scratch;               /* at least 2*ctx->pairs doubles owned by the calling thread */
  char* err;                     /* out: one line on GM_ERROR */
  size_t err_len;
  /* appended within ABI 2 (read only where struct_size covers them): */
  const gm_contact_geometry* contacts; /* non-NULL when the metric declares GM_NEEDS_CONTACTS */
  double* terms;                 /* out: count * gm_metric.term_count values, candidate-major;
                                    NULL when the metric declares no terms. A term left NaN
                                    was not computed for that candidate and is not written. */
} gm_score_args;

/* Must be thread-safe: the host calls it concurrently from every worker
 * thread on disjoint batches. */
typedef int (*gm_metric_score_fn)(const gm_score_args* args);

/* One metric, registered with gm_registrar.add_metric. The table and what
 * it points to must stay valid while the plugin is loaded (static storage). */
typedef struct gm_metric {
  uint32_t struct_size;          /* sizeof(gm_metric) */
  const char* name;              /* what --metric names: letters, digits, - + _ . */
  const char* description;
  int32_t id;                    /* thesis number 1..7 (--metric N), or 0 */
  uint32_t needs;                /* GM_NEEDS_* */
  uint32_t param_count;
  const gm_param_info* params;
  gm_metric_score_fn score;
  uint32_t gpu_formula;          /* GM_GPU_*: the device formula `score` equals */
  /* appended within ABI 2 (a table whose struct_size ends before them has none): */
  uint32_t term_count;           /* the metric's own per-candidate terms (at most 8) */
  const char* const* term_names; /* term_count names (letters, digits, _), written with the
                                    probe terms of a grasp (grasps.json) */
} gm_metric;

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_ABI_METRIC_H */
