#include "graspmap/metric_set.hpp"

#include "graspmap/core/text.hpp"
#include "graspmap/plugin_errors.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace graspmap {

std::vector<std::pair<std::string, double>> SelectedMetric::params() const {
  std::vector<std::pair<std::string, double>> out;
  for (uint32_t i = 0; i < api->param_count; ++i) out.emplace_back(api->params[i].name, values[i]);
  return out;
}

bool parse_finite(const std::string& text, double* value) {
  const char* s = text.c_str();
  char* end = nullptr;
  errno = 0;
  double v = std::strtod(s, &end);
  if (text.empty() || end != s + text.size() || errno == ERANGE || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

double parse_number(const std::string& text, const std::string& what) {
  double v = 0;
  if (!parse_finite(text, &v)) throw std::runtime_error(what + ": '" + text + "' is not a finite number");
  return v;
}

std::string param_range_error(const gm_param_info& p, double v) {
  if ((p.flags & GM_PARAM_INTEGER) && v != std::floor(v)) return "must be an integer";
  if (p.flags & GM_PARAM_HAS_MIN) {
    if ((p.flags & GM_PARAM_MIN_EXCLUSIVE) ? !(v > p.min_value) : !(v >= p.min_value))
      return std::string("must be ") + ((p.flags & GM_PARAM_MIN_EXCLUSIVE) ? "> " : ">= ") + number_text(p.min_value, 17);
  }
  if (p.flags & GM_PARAM_HAS_MAX) {
    if ((p.flags & GM_PARAM_MAX_EXCLUSIVE) ? !(v < p.max_value) : !(v <= p.max_value))
      return std::string("must be ") + ((p.flags & GM_PARAM_MAX_EXCLUSIVE) ? "< " : "<= ") + number_text(p.max_value, 17);
  }
  return "";
}

std::vector<SelectedMetric> select_metrics(const PluginRegistry& reg, const std::string& list,
                                           const std::vector<std::string>& params) {
  std::vector<SelectedMetric> out;
  std::stringstream ss(list);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty()) throw MetricListError(MetricListError::Why::empty_entry, list, "");
    const LoadedPlugin& p = reg.metric(item);
    for (const SelectedMetric& m : out)
      if (m.plugin == &p) throw MetricListError(MetricListError::Why::named_twice, list, item);
    SelectedMetric m;
    m.plugin = &p;
    m.api = p.metric();
    m.name = p.name;
    m.id = m.api->id;
    m.gpu_formula = p.gpu_formula();
    for (uint32_t i = 0; i < m.api->param_count; ++i) m.values.push_back(m.api->params[i].default_value);
    out.push_back(std::move(m));
  }
  if (out.empty()) throw MetricListError(MetricListError::Why::empty, list, "");
  for (const std::string& kv : params) {
    size_t eq = kv.find('=');
    if (eq == std::string::npos || eq == 0) throw ParamSyntaxError(kv);
    const std::string key = kv.substr(0, eq), text = kv.substr(eq + 1);
    double v = 0;
    if (!parse_finite(text, &v)) throw ParamNotANumber(key, text);
    bool used = false;
    for (SelectedMetric& m : out)
      for (uint32_t i = 0; i < m.api->param_count; ++i)
        if (key == m.api->params[i].name) {
          std::string why = param_range_error(m.api->params[i], v);
          if (!why.empty()) throw ParamOutOfRange(key, text, why);
          m.values[i] = v;
          used = true;
        }
    if (!used) {
      std::vector<std::string> names;
      for (const SelectedMetric& m : out)
        for (uint32_t i = 0; i < m.api->param_count; ++i)
          if (std::find(names.begin(), names.end(), m.api->params[i].name) == names.end())
            names.push_back(m.api->params[i].name);
      std::string known;
      for (const std::string& n : names) known += (known.empty() ? "" : ", ") + n;
      throw std::runtime_error("unknown parameter '" + key + "' for metric " + list +
                               "; its parameters are: " + known);
    }
  }
  return out;
}

uint32_t metric_needs(const std::vector<SelectedMetric>& m) {
  uint32_t n = 0;
  for (const SelectedMetric& s : m) n |= s.api->needs;
  return n;
}

}  // namespace graspmap
