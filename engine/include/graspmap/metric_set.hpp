// The metrics of one run and their effective parameters (spec section 6: one
// flat namespace; an unknown name or an invalid value is an error).
#pragma once

#include <map>
#include <string>
#include <utility>
#include <vector>

#include "graspmap/plugin_host.hpp"

namespace graspmap {

struct SelectedMetric {
  const LoadedPlugin* plugin = nullptr;
  const gm_metric* api = nullptr;  // plugin->metric(); call its score through plugin->score()
  std::string name;
  int32_t id = 0;
  uint32_t gpu_formula = 0;    // GM_GPU_*: evaluated on the GPU by --backend cuda; 0: CPU only
  std::vector<double> values;  // in the order of api->params
  std::vector<std::pair<std::string, double>> params() const;
};

// Parses a strict number: the whole string, finite. False when it is not one.
bool parse_finite(const std::string& text, double* value);
// parse_finite that throws naming `what` when `text` is not a number.
double parse_number(const std::string& text, const std::string& what);

// Checks `value` against a parameter's declared range; returns the reason or "".
std::string param_range_error(const gm_param_info& p, double value);

// Resolves a metric list ("1,5,7") and parameter settings ("k=v") into
// selected metrics; throws the errors of plugin_errors.hpp (or, for an
// unknown metric or parameter, a runtime_error listing the known ones).
std::vector<SelectedMetric> select_metrics(const PluginRegistry& reg, const std::string& metric_list,
                                           const std::vector<std::string>& params);

uint32_t metric_needs(const std::vector<SelectedMetric>& m);

}  // namespace graspmap
