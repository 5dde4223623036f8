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
} gm_metric;

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_ABI_METRIC_H */
