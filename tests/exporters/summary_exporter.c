/* Test exporter (C): writes what it sees of the run view as plain text, so
 * the tests can check the view against grasps.json and map.ply. */
#include <stddef.h>
#include <stdio.h>
#include <string.h>

#include "graspmap/abi/v1.h" /* an ABI 1 plugin: the host adapts it */

static int export_run(const gm_run_view* v, const gm_output_sink* out, char* err, size_t err_len) {
  char buf[4096];
  size_t i;
  double best = 0;
  int n, f;
  if (v->struct_size < sizeof(gm_run_view)) {
    strncpy(err, "old host", err_len);
    return GM_ERROR;
  }
  for (i = 0; i < v->voxel_count; ++i)
    if (v->value[i] > best) best = v->value[i];
  n = snprintf(buf, sizeof buf,
               "metric %s %d\nleaf %.17g\nrolls %u\nvoxels %zu\ngrasps %zu\nbest %.17g\ngripper %s %.17g\n"
               "params %zu\nproperties %zu\nfolder %s\n",
               v->metric_name, (int)v->metric_id, v->leaf, (unsigned)v->rolls, v->voxel_count, v->grasp_count, best,
               v->gripper_name, v->gripper_width, v->metric_param_count, v->property_count, v->output_folder);
  /* Appended within ABI 1: read only when the host's view covers it. */
  if (v->struct_size >= offsetof(gm_run_view, terms_computed) + sizeof v->terms_computed)
    n += snprintf(buf + n, sizeof buf - (size_t)n, "terms_computed 0x%x\n", (unsigned)v->terms_computed);
  for (i = 0; i < v->grasp_count && n < 3500; ++i) {
    const gm_grasp_view* g = &v->grasps[i];
    n += snprintf(buf + n, sizeof buf - (size_t)n, "grasp %u %.17g %d %d %d %u %.17g %.17g\n", (unsigned)g->rank,
                  g->score, (int)g->voxel[0], (int)g->voxel[1], (int)g->voxel[2], (unsigned)g->roll_index,
                  v->roll_scores[(size_t)g->map_index * v->rolls + g->roll_index], g->position[0]);
  }
  f = out->open(out->host, "summary.txt", err, err_len);
  if (f < 0) return GM_ERROR;
  return out->write(out->host, f, buf, (size_t)n, err, err_len);
}

static const gm_exporter_api kApi = {sizeof(gm_exporter_api), "summary", "summary.txt", export_run};
static const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_EXPORTER, "test-summary-exporter", "0.0.1",
                                     "test exporter: the run view as text", &kApi};

GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
