/* Test exporter (C): opens a file, writes into it, then fails. The host must
 * discard the file and leave the output folder as it was. */
#include <string.h>

#include "graspmap/abi/v1.h" /* an ABI 1 plugin: the host adapts it */

static int export_run(const gm_run_view* run, const gm_output_sink* out, char* err, size_t err_len) {
  (void)run;
  int f = out->open(out->host, "partial.txt", err, err_len);
  if (f < 0) return GM_ERROR;
  if (out->write(out->host, f, "half", 4, err, err_len) != GM_OK) return GM_ERROR;
  strncpy(err, "refusing on purpose after writing half a file", err_len - 1);
  err[err_len - 1] = 0;
  return GM_ERROR;
}

static const gm_exporter_api kApi = {sizeof(gm_exporter_api), "fail", "partial.txt", export_run};
static const gm_plugin_info kInfo = {GM_ABI_VERSION, GM_KIND_EXPORTER, "test-fail-exporter", "0.0.1",
                                     "test exporter that always fails", &kApi};

GM_PLUGIN_EXPORT const gm_plugin_info* graspmap_plugin_info(void) { return &kInfo; }
