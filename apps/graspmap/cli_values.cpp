#include "cli_values.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

#include "graspmap/grid.hpp"

namespace graspmap::app {

namespace {

std::string g_range_error;

// Keeps the first complaint; the value becomes `placeholder`, which CLI11
// converts without a complaint of its own (the run stops before using it).
void refuse(std::string& value, const std::string& why, const char* placeholder) {
  if (g_range_error.empty()) g_range_error = why;
  value = placeholder;
}

// The whole of `text` as a double (strtod, as CLI11 reads it).
bool read_real(const std::string& text, double& v) {
  if (text.empty()) return false;
  char* end = nullptr;
  v = std::strtod(text.c_str(), &end);
  return end == text.c_str() + text.size();
}

}  // namespace

const std::string& range_error() { return g_range_error; }

CLI::Validator one_of(const std::string& option, const std::vector<std::string>& choices) {
  return CLI::Validator(
      [option, choices](std::string& v) {
        for (const std::string& c : choices)
          if (v == c) return std::string();
        refuse(v, choice_refusal(option, v, choices), choices.front().c_str());
        return std::string();
      },
      choice_list(choices));
}

CLI::Validator whole_number(const std::string& option, int64_t lo, int64_t hi) {
  const std::string range = std::to_string(lo) + " to " + std::to_string(hi);
  return CLI::Validator(
      [option, lo, hi](std::string& v) {
        char* end = nullptr;
        errno = 0;
        const long long n = v.empty() ? 0 : std::strtoll(v.c_str(), &end, 0);
        const bool whole = !v.empty() && end == v.c_str() + v.size();
        if (whole && errno == 0 && n >= lo && n <= hi) return std::string();
        double r;
        if (!whole && !read_real(v, r)) return std::string();  // no number: CLI11's exit 2
        refuse(v, whole_refusal({option.c_str(), lo, hi}, v), "0");
        return std::string();
      },
      "INT in [" + range + "]");
}

CLI::Validator real_number(const std::string& option, Sign sign, const std::string& unit) {
  return CLI::Validator(
      [option, sign, unit](std::string& v) {
        double r;
        if (!read_real(v, r)) return std::string();  // no number: CLI11's exit 2
        const RealRange range{option.c_str(), sign, unit.c_str()};
        if (in_range(range, r)) return std::string();
        refuse(v, real_refusal(range, v), "1");
        return std::string();
      },
      "NUMBER");
}

CLI::Validator whole_number(const WholeRange& range) { return whole_number(range.option, range.lo, range.hi); }

CLI::Validator real_number(const RealRange& range) { return real_number(range.option, range.sign, range.unit); }

CLI::Validator byte_size(const std::string& option) {
  return CLI::Validator(
      [option](std::string& v) {
        try {
          parse_bytes(v);
        } catch (const BytesOutOfRange& e) {
          refuse(v, option + " " + e.what() + "; leave " + option + " out for the memory available now", "1");
        } catch (const std::exception& e) {
          return std::string(e.what());  // malformed: CLI11's exit 2
        }
        return std::string();
      },
      "BYTES");
}

}  // namespace graspmap::app
