// Checks of option values that are spelled well but out of range, or name
// no known choice (docs/cli.md, "Exit status").
//
// outputs.md gives such a value exit 1 (a refused request, one line), and
// keeps exit 2 for a malformed command line (an unknown option, a missing or
// non-numeric argument). CLI11 reports every failed check as a parse error,
// so these validators do not fail the parse: they keep the first complaint
// (range_error()), let CLI11 finish (an unknown option or a missing value
// still wins, as exit 2), and main then reports the complaint. A value they
// refuse is replaced by a harmless one of the right type, so that CLI11's
// conversion does not turn "--top -3" into "non-numeric"; so they are
// attached with ->transform() (CLI11's ->check() may not change the value).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "graspmap/plan/request_checks.hpp"

namespace graspmap::app {

// The first out-of-range complaint of this parse, "" when none.
const std::string& range_error();

// One of `choices`.
CLI::Validator one_of(const std::string& option, const std::vector<std::string>& choices);

// A whole number in [lo, hi] (CLI11's own reading: decimal, 0x hex, 0 octal).
// A number that is not one (2.5, -3 for an unsigned option, 1e12) is out of
// range; text that is no number at all is left to CLI11 (exit 2).
CLI::Validator whole_number(const std::string& option, int64_t lo, int64_t hi);
CLI::Validator whole_number(const WholeRange& range);

// A finite real number; with `positive`, > 0; with `non_negative`, >= 0.
// NaN, inf and 1e999 are numbers CLI11 reads, and out of range here: an
// option whose "not given" is NaN (--leaf, --scale, --nms-radius) would
// otherwise take "nan" for "not given".
using Sign = NumberSign;
CLI::Validator real_number(const std::string& option, Sign sign, const std::string& unit = "");
CLI::Validator real_number(const RealRange& range);

// --max-memory: a size that parse_bytes reads; a well-formed size of 0 (or
// beyond 2^63 bytes) is out of range.
CLI::Validator byte_size(const std::string& option);

}  // namespace graspmap::app
