#include "graspmap/core/number_text.hpp"

#include <charconv>
#include <cstdio>
#include <sstream>

namespace graspmap {

std::string number_text(double v, int precision) {
  std::ostringstream o;
  o.precision(precision);
  o << v;
  return o.str();
}

std::string exact_text(double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

std::string si_text(double v, bool fixed) {
  char b[32];
  if (v >= 1e6)
    std::snprintf(b, sizeof b, fixed ? "%.2fM" : "%gM", v / 1e6);
  else if (v >= 1e3)
    std::snprintf(b, sizeof b, fixed ? "%.1fk" : "%gk", v / 1e3);
  else
    std::snprintf(b, sizeof b, fixed ? "%.0f" : "%g", v);
  return b;
}

}  // namespace graspmap
