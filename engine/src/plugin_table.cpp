// The checks every plugin table passes and the calls through a loaded table,
// for ABI 2 tables and ABI 1 ones adapted to them alike.
#include "plugin_table.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>

#include "graspmap/scoring.h"

namespace graspmap::plugin_detail {

namespace {

// The end of each table's last field in ABI 2's first tables: the least a
// plugin's struct_size may declare. Fields appended later end past it.
constexpr size_t kMetricMinSize = offsetof(gm_metric, gpu_formula) + sizeof(uint32_t);
constexpr size_t kReaderMinSize = offsetof(gm_reader, read) + sizeof(gm_reader_read_fn);
constexpr size_t kExporterMinSize = offsetof(gm_exporter, export_run) + sizeof(gm_exporter_export_fn);
constexpr uint32_t kMaxMetricTerms = 8;

template <class Table>
bool copy_covered(const Table* from, Table* to, size_t min_size) {
  if (from->struct_size < min_size) return false;
  *to = Table{};
  std::memcpy(static_cast<void*>(to), from, std::min<size_t>(from->struct_size, sizeof(Table)));
  to->struct_size = sizeof(Table);
  return true;
}

std::string check_metric(const LoadedPlugin& p) {
  const gm_metric& m = p.metric_table;
  if (!m.score && !p.abi1_callback) return "metric has no score callback";
  if (m.param_count && !m.params) return "metric declares parameters but no table";
  for (uint32_t i = 0; i < m.param_count; ++i)
    if (!m.params[i].name || !*m.params[i].name) return "metric parameter without a name";
  if (m.id < 0) return "metric id must be >= 0";
  if (m.term_count > kMaxMetricTerms)
    return "metric declares " + std::to_string(m.term_count) + " terms; at most " +
           std::to_string(kMaxMetricTerms) + " are allowed";
  if (m.term_count && !m.term_names) return "metric declares terms but no names";
  for (uint32_t i = 0; i < m.term_count; ++i) {
    const char* t = m.term_names[i];
    if (!t || !*t) return "metric term without a name";
    for (const char* c = t; *c; ++c)
      if (!(std::isalnum((unsigned char)*c) || *c == '_'))
        return "metric term '" + std::string(t) + "' has characters other than letters, digits, _";
  }
  if (const uint32_t f = m.gpu_formula) {
    if (f > GM_GPU_THESIS_M7)
      return "metric declares GPU formula " + std::to_string(f) + "; known are 1..7 (GM_GPU_THESIS_M1..M7) or 0";
    if (m.param_count != gm_thesis_param_count(f))
      return "metric declares GPU formula M" + std::to_string(f) + ", which reads " +
             std::to_string(gm_thesis_param_count(f)) + " parameters, but has " + std::to_string(m.param_count);
  }
  return "";
}

std::string check_exporter(const LoadedPlugin& p) {
  const gm_exporter& x = p.exporter_table;
  if (!x.export_run && !p.abi1_callback) return "exporter has no export_run callback";
  if (!x.format || !*x.format) return "exporter has no format name";
  for (const char* c = x.format; *c; ++c)
    if (!(std::isalnum((unsigned char)*c) || *c == '-' || *c == '_'))
      return "exporter format '" + std::string(x.format) + "' has characters other than letters, digits, - _";
  return "";
}

}  // namespace

std::string check_name(const char* name, const std::string& what) {
  if (!name || !*name) return what + " has no name";
  for (const char* c = name; *c; ++c)
    if (!(std::isalnum((unsigned char)*c) || *c == '-' || *c == '+' || *c == '_' || *c == '.'))
      return "plugin name '" + std::string(name) + "' has characters other than letters, digits, - + _ .";
  return "";
}

std::string check_table(const LoadedPlugin& p) {
  switch (p.kind) {
    case PluginKind::metric: return check_metric(p);
    case PluginKind::reader:
      return p.reader_table.read || p.abi1_callback ? "" : "reader has no read callback";
    case PluginKind::exporter: return check_exporter(p);
  }
  return "";
}

bool copy_metric(const gm_metric* from, gm_metric* to) { return copy_covered(from, to, kMetricMinSize); }
bool copy_reader(const gm_reader* from, gm_reader* to) { return copy_covered(from, to, kReaderMinSize); }
bool copy_exporter(const gm_exporter* from, gm_exporter* to) { return copy_covered(from, to, kExporterMinSize); }

}  // namespace graspmap::plugin_detail

namespace graspmap {

int LoadedPlugin::score(const gm_score_args& a) const {
  return abi1_callback ? plugin_detail::score_abi1(abi1_callback, a) : metric_table.score(&a);
}

int LoadedPlugin::read(const gm_read_args& a) const {
  return abi1_callback ? plugin_detail::read_abi1(abi1_callback, a) : reader_table.read(&a);
}

int LoadedPlugin::export_run(const gm_export_args& a) const {
  return abi1_callback ? plugin_detail::export_abi1(abi1_callback, a) : exporter_table.export_run(&a);
}

}  // namespace graspmap
