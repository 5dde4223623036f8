#include "graspmap/core/text.hpp"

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


std::vector<std::string> split_nonempty(const std::string& text, char separator) {
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= text.size()) {
    size_t end = text.find(separator, start);
    if (end == std::string::npos) end = text.size();
    if (end > start) out.push_back(text.substr(start, end - start));
    start = end + 1;
  }
  return out;
}

}  // namespace graspmap
