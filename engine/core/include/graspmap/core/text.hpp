// Small text helpers shared by the engine and io: a number as the messages
// print it, and a separated list.
#pragma once

#include <string>
#include <vector>

namespace graspmap {

// `v` as an ostream prints it with this many significant digits (6: the
// messages' short form; 17: every bit of a double).
std::string format_number(double v, int precision);

// The non-empty entries of `text` between `separator`s, in order
// ("a::b:" -> {"a", "b"}).
std::vector<std::string> split_nonempty(const std::string& text, char separator);

}  // namespace graspmap
