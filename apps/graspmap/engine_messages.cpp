#include "engine_messages.hpp"

#include "graspmap/plugin_errors.hpp"

namespace graspmap::app {

namespace {

// --metric, --param, --formats and --reader carry what these errors name.
std::string metric_list_line(const MetricListError& e) {
  switch (e.why) {
    case MetricListError::Why::empty_entry: return "--metric '" + e.list + "' has an empty entry";
    case MetricListError::Why::named_twice: return "--metric names '" + e.item + "' twice";
    case MetricListError::Why::empty: break;
  }
  return "--metric is empty; name a metric or its number";
}

}  // namespace

std::string error_line(const std::exception& e) {
  if (auto* m = dynamic_cast<const MetricListError*>(&e)) return metric_list_line(*m);
  if (auto* p = dynamic_cast<const ParamSyntaxError*>(&e))
    return "--param '" + p->setting + "' is not of the form name=value";
  if (auto* p = dynamic_cast<const ParamNotANumber*>(&e))
    return "--param " + p->name + ": '" + p->value + "' is not a finite number";
  if (auto* p = dynamic_cast<const ParamOutOfRange*>(&e))
    return "--param " + p->name + "=" + p->value + " is out of range: it " + p->reason;
  if (auto* r = dynamic_cast<const NoReaderFor*>(&e))
    return "no reader for '" + r->source + "'" + (r->extension.empty() ? "" : " (extension ." + r->extension + ")") +
           "; readers found: " + r->readers + "; convert the file or name a reader with --reader";
  if (auto* f = dynamic_cast<const UnknownFormat*>(&e))
    return "unknown output format '" + f->format + "' in --formats; formats found: " + f->formats;
  return e.what();
}

}  // namespace graspmap::app
