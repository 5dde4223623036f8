#include "graspmap/core/memory_budget.hpp"

#include <atomic>
#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <stdexcept>

namespace graspmap {

static uint64_t read_number_file(const char* path) {
  std::ifstream f(path);
  std::string s;
  if (!(f >> s) || s == "max") return 0;
  try {
    return std::stoull(s);
  } catch (...) {
    return 0;
  }
}

uint64_t available_memory_bytes() {
  uint64_t avail = 0;
  {
    std::ifstream f("/proc/meminfo");
    std::string key;
    uint64_t kb = 0;
    std::string unit;
    while (f >> key >> kb >> unit) {
      if (key == "MemAvailable:") {
        avail = kb * 1024u;
        break;
      }
    }
  }
  // cgroup v2, then v1.
  uint64_t limit = read_number_file("/sys/fs/cgroup/memory.max");
  uint64_t usage = read_number_file("/sys/fs/cgroup/memory.current");
  if (limit == 0) {
    limit = read_number_file("/sys/fs/cgroup/memory/memory.limit_in_bytes");
    usage = read_number_file("/sys/fs/cgroup/memory/memory.usage_in_bytes");
    if (limit > (uint64_t(1) << 60)) limit = 0;  // v1 reports "unlimited" as a huge number
  }
  if (limit > 0) {
    uint64_t room = limit > usage ? limit - usage : 0;
    if (avail == 0 || room < avail) avail = room;
  }
  return avail;
}

std::string format_bytes(uint64_t bytes) {
  char buf[64];
  const double b = double(bytes);
  if (b >= 1024.0 * 1024 * 1024)
    std::snprintf(buf, sizeof buf, "%.2f GiB", b / (1024.0 * 1024 * 1024));
  else if (b >= 1024.0 * 1024)
    std::snprintf(buf, sizeof buf, "%.1f MiB", b / (1024.0 * 1024));
  else if (b >= 1024.0)
    std::snprintf(buf, sizeof buf, "%.1f KiB", b / 1024.0);
  else
    std::snprintf(buf, sizeof buf, "%" PRIu64 " B", bytes);
  return buf;
}

namespace {
std::atomic<uint64_t> g_budget{0};  // set_memory_budget's; 0: none set
std::mutex g_set_by_mutex;
std::string g_set_by;  // guarded by g_set_by_mutex
}  // namespace

uint64_t memory_budget_bytes() {
  const uint64_t b = g_budget.load(std::memory_order_relaxed);
  return b != 0 ? b : available_memory_bytes();
}

void set_memory_budget(uint64_t bytes, const std::string& set_by) {
  std::lock_guard<std::mutex> lock(g_set_by_mutex);
  g_set_by = bytes != 0 ? set_by : "";
  g_budget.store(bytes, std::memory_order_relaxed);
}

std::string memory_budget_set_by() {
  std::lock_guard<std::mutex> lock(g_set_by_mutex);
  return g_set_by;
}

bool memory_budget_is_set() { return g_budget.load(std::memory_order_relaxed) != 0; }

uint64_t parse_bytes(const std::string& text) {
  const std::invalid_argument bad("'" + text +
                                  "' is not a size in bytes: give a number with an optional K, M, G or T "
                                  "(powers of 1024), e.g. 512M or 4G");
  // A plain decimal number (no sign, exponent, hex, inf or nan), then the unit.
  const size_t pos = text.find_first_not_of("0123456789.");
  const std::string number = text.substr(0, pos);
  if (number.empty() || !std::isdigit(static_cast<unsigned char>(number[0])) ||
      number.find('.') != number.rfind('.'))
    throw bad;
  std::string unit = pos == std::string::npos ? "" : text.substr(pos);
  double scale = 1;
  static const std::string prefixes = "KMGT";
  const size_t p = unit.empty() ? std::string::npos : prefixes.find(char(std::toupper(static_cast<unsigned char>(unit[0]))));
  if (p != std::string::npos) {
    scale = std::pow(1024.0, double(p + 1));
    unit = unit.substr(1);
    if (unit == "iB" || unit == "ib") unit.clear();
  }
  if (!(unit.empty() || unit == "B" || unit == "b")) throw bad;
  const double bytes = std::strtod(number.c_str(), nullptr) * scale;  // digits and one dot: always read
  if (!(bytes >= 1) || !(bytes <= 9.2e18))
    throw BytesOutOfRange("'" + text + "' is out of range: a size is at least 1 byte and below 2^63 bytes, e.g. 512M or 4G");
  return uint64_t(bytes);
}

void require_memory(uint64_t bytes, const std::string& what) {
  const bool user = memory_budget_is_set();
  uint64_t avail = memory_budget_bytes();
  if (avail != 0 && bytes > avail) {
    const std::string set_by = memory_budget_set_by();
    throw std::runtime_error(what + " needs " + format_bytes(bytes) + " but only " + format_bytes(avail) +
                             (user ? " of memory is allowed" + (set_by.empty() ? "" : " (" + set_by + ")")
                                   : std::string(" of memory is available")) +
                             "; use a coarser leaf size, a region of interest, or a machine with more memory");
  }
}

}  // namespace graspmap
