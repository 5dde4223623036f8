#include "graspmap/plugin_errors.hpp"

#include <utility>

namespace graspmap {

namespace {

std::string metric_list_text(MetricListError::Why why, const std::string& list, const std::string& item) {
  switch (why) {
    case MetricListError::Why::empty_entry: return "the metric list '" + list + "' has an empty entry";
    case MetricListError::Why::named_twice: return "the metric list names '" + item + "' twice";
    case MetricListError::Why::empty: break;
  }
  return "the metric list is empty";
}

}  // namespace

MetricListError::MetricListError(Why w, std::string l, std::string i)
    : std::runtime_error(metric_list_text(w, l, i)), why(w), list(std::move(l)), item(std::move(i)) {}

ParamSyntaxError::ParamSyntaxError(std::string s)
    : std::runtime_error("parameter setting '" + s + "' is not of the form name=value"), setting(std::move(s)) {}

ParamNotANumber::ParamNotANumber(std::string n, std::string v)
    : std::runtime_error("parameter " + n + ": '" + v + "' is not a finite number"),
      name(std::move(n)), value(std::move(v)) {}

ParamOutOfRange::ParamOutOfRange(std::string n, std::string v, std::string r)
    : std::runtime_error("parameter " + n + "=" + v + " is out of range: it " + r),
      name(std::move(n)), value(std::move(v)), reason(std::move(r)) {}

NoReaderFor::NoReaderFor(std::string s, std::string e, std::string r)
    : std::runtime_error("no reader for '" + s + "'" + (e.empty() ? "" : " (extension ." + e + ")") +
                         "; readers found: " + r),
      source(std::move(s)), extension(std::move(e)), readers(std::move(r)) {}

UnknownFormat::UnknownFormat(std::string f, std::string known)
    : std::runtime_error("unknown output format '" + f + "'; formats found: " + known),
      format(std::move(f)), formats(std::move(known)) {}

}  // namespace graspmap
