// ABI 1 plugins (graspmap/abi/v1.h): one metric, reader or exporter per
// library, whose callbacks take their arguments one by one. Their tables are
// copied into ABI 2's form and their callbacks called through these adapters.
#include "plugin_table.hpp"

#include "graspmap/abi/v1.h"

namespace graspmap::plugin_detail {

namespace {

// A metric table's GM_GPU_* formula: 0 for a table that ends before the field.
uint32_t metric_gpu_formula(const gm_metric_api* m) {
  if (m->struct_size < offsetof(gm_metric_api, gpu_formula) + sizeof(uint32_t)) return 0;
  return m->gpu_formula;
}

template <class Fn>
void (*generic(Fn fn))() {
  return reinterpret_cast<void (*)()>(fn);
}

// The ABI 2 table of `kind` in `out`, with what every ABI 1 descriptor gives.
template <class Table>
Table& table_of(LoadedPlugin* out, PluginKind kind, Table LoadedPlugin::*slot, const gm_plugin_info* info) {
  out->kind = kind;
  Table& t = out->*slot;
  t.struct_size = sizeof t;
  t.name = info->name;
  t.description = info->description;
  return t;
}

std::string adopt_metric(const gm_plugin_info* info, LoadedPlugin* out) {
  auto m = static_cast<const gm_metric_api*>(info->api);
  if (m->struct_size < GM_METRIC_API_MIN_SIZE) return "metric API table is smaller than this ABI's";
  gm_metric& t = table_of(out, PluginKind::metric, &LoadedPlugin::metric_table, info);
  t.id = m->id;
  t.needs = m->needs;
  t.param_count = m->param_count;
  t.params = m->params;
  t.gpu_formula = metric_gpu_formula(m);
  out->abi1_callback = generic(m->score);
  return "";
}

std::string adopt_reader(const gm_plugin_info* info, LoadedPlugin* out) {
  auto r = static_cast<const gm_reader_api*>(info->api);
  if (r->struct_size < sizeof(gm_reader_api)) return "reader API table is smaller than this ABI's";
  gm_reader& t = table_of(out, PluginKind::reader, &LoadedPlugin::reader_table, info);
  t.extensions = r->extensions;
  t.prefixes = r->prefixes;
  out->abi1_callback = generic(r->read);
  return "";
}

std::string adopt_exporter(const gm_plugin_info* info, LoadedPlugin* out) {
  auto x = static_cast<const gm_exporter_api*>(info->api);
  if (x->struct_size < sizeof(gm_exporter_api)) return "exporter API table is smaller than this ABI's";
  gm_exporter& t = table_of(out, PluginKind::exporter, &LoadedPlugin::exporter_table, info);
  t.format = x->format;
  t.files = x->files;
  out->abi1_callback = generic(x->export_run);
  return "";
}

}  // namespace

std::string adopt_abi1(const void* descriptor, LoadedPlugin* out) {
  auto info = static_cast<const gm_plugin_info*>(descriptor);
  std::string why = check_name(info->name, "descriptor");
  if (!why.empty()) return why;
  if (!info->version) return "descriptor has no version string";
  if (!info->api) return "descriptor has no API table";
  out->abi_version = GM_ABI_VERSION_1;
  out->name = info->name;
  out->version = info->version;
  if (info->kind == GM_KIND_METRIC) why = adopt_metric(info, out);
  else if (info->kind == GM_KIND_READER) why = adopt_reader(info, out);
  else if (info->kind == GM_KIND_EXPORTER) why = adopt_exporter(info, out);
  else return "unknown plugin kind " + std::to_string(info->kind);
  return why.empty() ? check_table(*out) : why;
}

int score_abi1(void (*callback)(), const gm_score_args& a) {
  return reinterpret_cast<gm_score_fn>(callback)(a.params, a.ctx, a.probes, a.count, a.scores, a.scratch, a.err,
                                                 a.err_len);
}

int read_abi1(void (*callback)(), const gm_read_args& a) {
  using Read = int (*)(const char*, const gm_option*, size_t, const gm_voxel_sink*, char*, size_t);
  return reinterpret_cast<Read>(callback)(a.source, a.options, a.option_count, a.sink, a.err, a.err_len);
}

int export_abi1(void (*callback)(), const gm_export_args& a) {
  using Export = int (*)(const gm_run_view*, const gm_output_sink*, char*, size_t);
  return reinterpret_cast<Export>(callback)(a.run, a.out, a.err, a.err_len);
}

}  // namespace graspmap::plugin_detail
