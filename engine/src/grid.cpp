#include "graspmap/grid.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace graspmap {

OccupancyGrid::OccupancyGrid(double leaf, const GridShape& shape)
    : leaf_(leaf), shape_(shape), wpr_(shape.words_per_row()) {
  words_.assign(size_t(wpr_ * shape.rows()), 0u);
}

bool OccupancyGrid::occupied(int32_t i, int32_t j, int32_t k) const {
  const uint64_t* r = row(j, k);
  if (!r) return false;
  int64_t di = int64_t(i) - shape_.min.i;
  if (di < 0 || di >= shape_.nx) return false;
  return (r[di >> 6] >> (di & 63)) & 1u;
}

void OccupancyGrid::set(int32_t i, int32_t j, int32_t k) { set_span(i, i, j, k); }

void OccupancyGrid::set_span(int32_t i0, int32_t i1, int32_t j, int32_t k) {
  int64_t dj = int64_t(j) - shape_.min.j, dk = int64_t(k) - shape_.min.k;
  if (dj < 0 || dj >= shape_.ny || dk < 0 || dk >= shape_.nz) return;
  int64_t a = std::max<int64_t>(int64_t(i0) - shape_.min.i, 0);
  int64_t b = std::min<int64_t>(int64_t(i1) - shape_.min.i, shape_.nx - 1);
  if (a > b) return;
  uint64_t* r = row_mut(dj, dk);
  int64_t wa = a >> 6, wb = b >> 6;
  uint64_t ma = ~uint64_t(0) << (a & 63);
  uint64_t mb = ~uint64_t(0) >> (63 - (b & 63));
  if (wa == wb) {
    r[wa] |= ma & mb;
    return;
  }
  r[wa] |= ma;
  for (int64_t w = wa + 1; w < wb; ++w) r[w] = ~uint64_t(0);
  r[wb] |= mb;
}

uint64_t OccupancyGrid::count_all() const {
  uint64_t n = 0;
  for (uint64_t w : words_) n += uint64_t(__builtin_popcountll(w));
  return n;
}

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

void require_memory(uint64_t bytes, const std::string& what) {
  uint64_t avail = available_memory_bytes();
  if (avail != 0 && bytes > avail)
    throw std::runtime_error(what + " needs " + format_bytes(bytes) + " but only " +
                             format_bytes(avail) +
                             " of memory is available; use a coarser leaf size, a region "
                             "of interest, or a machine with more memory");
}

}  // namespace graspmap
