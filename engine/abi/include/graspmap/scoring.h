/* The score formulas of spec section 6, one copy for every path.
 *
 * Plain C99 `static inline` functions over the ABI's gm_probes, so that the
 * built-in metric plugins, a user's plugin, the reference path and (later) a
 * GPU path evaluate exactly the same expressions in the same order. Compile
 * callers with -ffp-contract=off and without fast-math (spec section 7).
 */
#ifndef GRASPMAP_SCORING_H
#define GRASPMAP_SCORING_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#include "graspmap/abi/hd.h"
#include "graspmap/abi/metric.h"

#ifdef __cplusplus
extern "C" {
#endif

GM_HD static inline double gm_clamp(double v, double lo, double hi) {
  return v < lo ? lo : (v > hi ? hi : v);
}

GM_HD static inline double gm_clamp01(double v) { return gm_clamp(v, 0.0, 1.0); }

/* Collision factor f of spec section 5. */
GM_HD static inline double gm_collision_factor(const gm_probes* p, double penalty) {
  if (p->region_total == 0) return p->collisions == 0 ? 1.0 : 0.0;
  double f = 1.0 - penalty * (double)p->collisions / (double)p->region_total;
  return f > 0.0 ? f : 0.0;
}

/* M1, voxel superimposition. */
GM_HD static inline double gm_m1(const gm_probes* p, double reward, double penalty) {
  if (p->region_total == 0) return 0.0;
  double s = (reward * (double)p->region_occupied - penalty * (double)p->collisions) /
             (reward * (double)p->region_total);
  return gm_clamp01(s);
}

/* M2, contact-normal histogram. */
GM_HD static inline double gm_m2(const gm_probes* p, double penalty, double w,
                                 double sigma_s) {
  if (p->hits_with_normal == 0 || p->rays == 0) return 0.0;
  double n = (double)p->hits_with_normal;
  double sum = 0.0;
  for (uint32_t r = 0; r < p->rays; ++r)
    if (p->ray[r].hit && p->ray[r].has_normal) sum += p->ray[r].angle_deg;
  double mu = sum / n;
  double ss = 0.0;
  for (uint32_t r = 0; r < p->rays; ++r)
    if (p->ray[r].hit && p->ray[r].has_normal) {
      double d = p->ray[r].angle_deg - mu;
      ss += d * d;
    }
  double sigma = sqrt(ss / n);
  double s = w * (1.0 - mu / 90.0) + (1.0 - w) * sigma_s / (sigma > sigma_s ? sigma : sigma_s);
  double m = s * ((double)p->hits_with_normal / (double)p->rays) *
             gm_collision_factor(p, penalty);
  return gm_clamp01(m);
}

/* M4, antipodal rays. */
GM_HD static inline double gm_m4(const gm_probes* p, double penalty, double z) {
  if (p->rays == 0) return 0.0;
  double sum = 0.0;
  for (uint32_t r = 0; r < p->rays; ++r) {
    if (!p->ray[r].hit) continue;
    if (p->ray[r].has_normal)
      sum += gm_clamp((z - p->ray[r].angle_deg) / z, -1.0, 1.0);
    else
      sum += -1.0;
  }
  double m = (sum / (double)p->rays) * gm_collision_factor(p, penalty);
  return gm_clamp01(m);
}

/* The coplanarity bin of a hit at depth d (spec M5). */
GM_HD static inline double gm_depth_bin(double d, double width, double bins) {
  double x = d / width * bins;
  double r = floor(x + 0.5);
  if (fabs(x - r) <= 1e-9) x = r;
  double b = floor(x);
  return b < bins - 1.0 ? b : bins - 1.0;
}

/* Sorts n doubles ascending in place (insertion sort: n is a side's ray count). */
GM_HD static inline void gm_sort_small(double* v, uint32_t n) {
  for (uint32_t i = 1; i < n; ++i) {
    double x = v[i];
    uint32_t j = i;
    while (j > 0 && v[j - 1] > x) {
      v[j] = v[j - 1];
      --j;
    }
    v[j] = x;
  }
}

/* s_side of M5 over one side's hits (side 0 = left rays, 1 = right rays).
 * `scratch` holds at least P doubles. */
GM_HD static inline double gm_m5_side(const gm_probes* p, uint32_t side, double width,
                                      double bins, double w, double sigma_s,
                                      double* scratch) {
  uint32_t n = 0;
  double sum = 0.0;
  for (uint32_t r = side; r < p->rays; r += 2) {
    if (!p->ray[r].hit) continue;
    double b = gm_depth_bin(p->ray[r].depth, width, bins);
    scratch[n++] = b;
    sum += b;
  }
  if (n == 0) return 0.0;
  double mu = sum / (double)n;
  double ss = 0.0;
  for (uint32_t i = 0; i < n; ++i) {
    double d = scratch[i] - mu;
    ss += d * d;
  }
  double sigma = sqrt(ss / (double)n);
  gm_sort_small(scratch, n);
  double median = (n % 2 == 1) ? scratch[n / 2] : (scratch[n / 2 - 1] + scratch[n / 2]) / 2.0;
  return w * (1.0 - fabs(mu - median) / bins) +
         (1.0 - w) * sigma_s / (sigma > sigma_s ? sigma : sigma_s);
}

/* M5, contact coplanarity. */
GM_HD static inline double gm_m5(const gm_probes* p, double width, double penalty,
                                 double bins, double sigma_s, double w, double* scratch) {
  if (p->rays == 0) return 0.0;
  double sl = gm_m5_side(p, 0, width, bins, w, sigma_s, scratch);
  double sr = gm_m5_side(p, 1, width, bins, w, sigma_s, scratch);
  double m = ((sl + sr) / 2.0) * ((double)p->hits / (double)p->rays) *
             gm_collision_factor(p, penalty);
  return gm_clamp01(m);
}

/* M3, M6, M7: a*M1 + (1-a)*Mx of clamped scores, clamped again. */
GM_HD static inline double gm_composite(double a, double m1, double mx) {
  return gm_clamp01(a * m1 + (1.0 - a) * mx);
}

/* Parameters gm_thesis_score reads for metric `id` (0 for an unknown one). */
GM_HD static inline uint32_t gm_thesis_param_count(uint32_t id) {
  static const uint8_t n[8] = {0, 2, 3, 5, 2, 4, 4, 6};
  return id < 8 ? n[id] : 0u;
}

/* The seven thesis metrics by number (GM_GPU_THESIS_M1..M7), with their
 * parameters in the order the built-in plugins declare them:
 *   1 reward, penalty                       4 penalty, zero_crossing
 *   2 penalty, normal_weight, angle_sat.    5 penalty, bin_steps, bin_sat., coplanarity_weight
 *   3 reward, penalty, normal_weight, angle_saturation, m1_weight
 *   6 reward, penalty, zero_crossing, m1_weight
 *   7 reward, penalty, bin_steps, bin_saturation, coplanarity_weight, m1_weight
 * The built-in plugins score through it and the cuda backend's kernel calls
 * it: one copy of every formula. `scratch` holds at least `pairs` doubles.
 * Returns 0 for an unknown number. */
GM_HD static inline double gm_thesis_score(uint32_t id, const double* p, const gm_metric_context* c,
                                           const gm_probes* pr, double* scratch) {
  switch (id) {
    case GM_GPU_THESIS_M1: return gm_m1(pr, p[0], p[1]);
    case GM_GPU_THESIS_M2: return gm_m2(pr, p[0], p[1], p[2]);
    case GM_GPU_THESIS_M3: return gm_composite(p[4], gm_m1(pr, p[0], p[1]), gm_m2(pr, p[1], p[2], p[3]));
    case GM_GPU_THESIS_M4: return gm_m4(pr, p[0], p[1]);
    case GM_GPU_THESIS_M5: return gm_m5(pr, c->width, p[0], p[1], p[2], p[3], scratch);
    case GM_GPU_THESIS_M6: return gm_composite(p[3], gm_m1(pr, p[0], p[1]), gm_m4(pr, p[1], p[2]));
    case GM_GPU_THESIS_M7:
      return gm_composite(p[5], gm_m1(pr, p[0], p[1]), gm_m5(pr, c->width, p[1], p[2], p[3], p[4], scratch));
    default: return 0.0;
  }
}

#ifdef __cplusplus
}
#endif

#endif /* GRASPMAP_SCORING_H */
