// What choosing metrics, parameters, readers and output formats refuses, in
// the engine's own terms: the value given, the names known. The engine knows
// no command line; apps/graspmap/error_text.cpp words each of these for
// the flag it came from. what() is the engine's wording, without a flag.
#pragma once

#include <stdexcept>
#include <string>

namespace graspmap {

// A list of metrics ("1,5,7") with an empty entry, a metric twice, or none.
struct MetricListError : std::runtime_error {
  enum class Why { empty_entry, named_twice, empty };
  Why why;
  std::string list;  // the whole list as given
  std::string item;  // the metric named twice
  MetricListError(Why w, std::string l, std::string i);
};

// A parameter setting that is not of the form name=value.
struct ParamSyntaxError : std::runtime_error {
  std::string setting;
  explicit ParamSyntaxError(std::string s);
};

// A parameter's value that is not a finite number.
struct ParamNotANumber : std::runtime_error {
  std::string name, value;
  ParamNotANumber(std::string n, std::string v);
};

// A parameter's value outside the range its metric declares.
struct ParamOutOfRange : std::runtime_error {
  std::string name, value;
  std::string reason;  // param_range_error's: "must be >= 0"
  ParamOutOfRange(std::string n, std::string v, std::string r);
};

// A source that no reader takes by prefix or extension.
struct NoReaderFor : std::runtime_error {
  std::string source;
  std::string extension;  // "" when the source has none
  std::string readers;    // the readers found and what they read, "; "-separated, or "none"
  NoReaderFor(std::string s, std::string e, std::string r);
};

// An output format that no exporter writes.
struct UnknownFormat : std::runtime_error {
  std::string format;
  std::string formats;  // the formats found, ","-separated, or "none (see `graspmap plugins`)"
  UnknownFormat(std::string f, std::string known);
};

}  // namespace graspmap
