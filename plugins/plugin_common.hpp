// Shared by the built-in plugins of every kind: the one-line error message
// written into the host's buffer (plugin_abi.h: errors are reported, never
// thrown across the boundary).
#pragma once

#include <algorithm>
#include <cstring>
#include <string>

namespace graspmap::plugins {

inline void put_error(char* err, size_t len, const std::string& msg) {
  if (!err || !len) return;
  size_t n = std::min(msg.size(), len - 1);
  std::memcpy(err, msg.data(), n);
  err[n] = 0;
}

}  // namespace graspmap::plugins
