// Prompt interruption of the long phases (reading aside: a reader plugin
// runs to its end). The app owns one flag, set by its SIGINT/SIGTERM handler;
// the phases poll it and the app turns Interrupted into exit status 3.
#pragma once

#include <atomic>
#include <stdexcept>

namespace graspmap {

struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

inline bool cancelled(const std::atomic<bool>* flag) {
  return flag && flag->load(std::memory_order_relaxed);
}

// Throws Interrupted once the flag is set.
inline void throw_if_cancelled(const std::atomic<bool>* flag) {
  if (cancelled(flag)) throw Interrupted();
}

}  // namespace graspmap
