// The --metric list and --param values (select_metrics, parse_number,
// param_range_error), against the built-in metrics' real library (M7 the
// default, compiled in from plugins/metrics) and a second one with an exclusive
// upper bound. Input: the first line is the --metric list, each further line
// one --param NAME=VALUE. Accepted values must be finite and in range.
#include <cmath>
#include <cstdint>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "graspmap/metric_set.hpp"

extern "C" const gm_plugin_library_info* graspmap_plugin_info(void);  // the seven thesis metrics

using namespace graspmap;

namespace {

int zero_score(const gm_score_args* a) {
  for (size_t i = 0; i < a->count; ++i) a->scores[i] = 0;
  return GM_OK;
}
const gm_param_info kAngle[] = {
    {"zero_crossing", 45, 0, 90, GM_PARAM_HAS_MIN | GM_PARAM_MIN_EXCLUSIVE | GM_PARAM_HAS_MAX | GM_PARAM_MAX_EXCLUSIVE,
     "angle"},
    {"bin_steps", 100, 1, 0, GM_PARAM_HAS_MIN | GM_PARAM_INTEGER, "shared with M7"}};
const gm_metric kAngleMetric = {sizeof(gm_metric), "fuzz-angle", "fuzz", 0, GM_NEEDS_RAYS, 2, kAngle, zero_score,
                                GM_GPU_NONE, 0, nullptr};
int register_angle(const gm_registrar* r) { return r->add_metric(r->host, &kAngleMetric); }
const gm_plugin_library_info kInfo = {GM_ABI_VERSION, "fuzz-angle", "1.0.0", register_angle};

const PluginRegistry& registry() {
  static PluginRegistry reg = [] {
    PluginRegistry r;
    if (!r.adopt("builtin:thesis", graspmap_plugin_info()) || !r.adopt("builtin:angle", &kInfo))
      fuzz::broken("the fuzz registry refused a descriptor");
    return r;
  }();
  return reg;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // parse_number alone, on the whole input.
  try {
    double v = parse_number(text, "fuzz");
    if (!std::isfinite(v)) fuzz::broken("parse_number accepted a non-finite value");
  } catch (const std::exception&) {
  }
  std::istringstream in(text);
  std::string list, line;
  std::getline(in, list);
  std::vector<std::string> params;
  while (std::getline(in, line)) params.push_back(line);
  std::vector<SelectedMetric> sel;
  try {
    sel = select_metrics(registry(), list, params);
  } catch (const std::exception&) {
    return 0;
  }
  if (sel.empty()) fuzz::broken("select_metrics accepted an empty selection");
  for (const SelectedMetric& m : sel)
    for (uint32_t i = 0; i < m.api->param_count; ++i) {
      if (!std::isfinite(m.values[i])) fuzz::broken("an accepted parameter is not finite");
      if (!param_range_error(m.api->params[i], m.values[i]).empty())
        fuzz::broken("an accepted parameter is out of its declared range");
    }
  return 0;
}
