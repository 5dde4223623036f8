#include "graspmap/plan/fragile_spec.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

namespace graspmap {

namespace {

std::vector<std::string> split_commas(const std::string& s) {
  std::vector<std::string> out;
  size_t start = 0;
  for (;;) {
    const size_t c = s.find(',', start);
    out.push_back(s.substr(start, c == std::string::npos ? std::string::npos : c - start));
    if (c == std::string::npos) return out;
    start = c + 1;
  }
}

FragileBox parse_box(const std::string& value) {
  const std::vector<std::string> parts = split_commas(value.substr(4));
  double v[6];
  bool ok = parts.size() == 6;
  for (size_t q = 0; ok && q < 6; ++q) {
    const char* s = parts[q].c_str();
    char* end = nullptr;
    v[q] = std::strtod(s, &end);
    ok = end != s && *end == 0 && std::isfinite(v[q]);
  }
  if (!ok) throw std::runtime_error("fragile box '" + value + "' is not box:X0,Y0,Z0,X1,Y1,Z1 (six finite numbers, metres)");
  FragileBox b;
  b.box.lo = {std::min(v[0], v[3]), std::min(v[1], v[4]), std::min(v[2], v[5])};
  b.box.hi = {std::max(v[0], v[3]), std::max(v[1], v[4]), std::max(v[2], v[5])};
  b.text = value;
  return b;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

}  // namespace

void add_fragile_spec(FragileSpec& spec, const std::string& value) {
  if (value.rfind("box:", 0) == 0) {
    spec.boxes.push_back(parse_box(value));
  } else if (ends_with(value, ".csv")) {
    spec.label_files.push_back(value);
  } else {
    const std::vector<std::string> patterns = split_commas(value);
    for (const std::string& p : patterns)
      if (p.empty()) throw std::runtime_error("fragile pattern list '" + value + "' holds an empty pattern");
    spec.patterns.insert(spec.patterns.end(), patterns.begin(), patterns.end());
  }
}

}  // namespace graspmap
