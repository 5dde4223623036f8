// Text the outputs and messages share: numbers as they write them, and a
// separated list.
#pragma once

#include <string>
#include <vector>

namespace graspmap {

// `precision` significant digits, as an ostream prints them ("0.0835").
std::string number_text(double v, int precision = 6);
// The shortest decimal form that reads back to the same double.
std::string exact_text(double v);
// With an M (from 1e6) or k (from 1e3) suffix: fixed decimals (2 before M,
// 1 before k, none without a suffix) for a table, else the shortest (%g).
std::string si_text(double v, bool fixed);

// The non-empty entries of `text` between `separator`s, in order
// ("a::b:" -> {"a", "b"}).
std::vector<std::string> split_nonempty(const std::string& text, char separator);

}  // namespace graspmap
