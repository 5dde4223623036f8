#include "command_errors.hpp"

#include <cstdio>
#include <exception>

#include "graspmap/core/cancel.hpp"
#include "graspmap/io/atomic_file.hpp"
#include "graspmap/plan/error_text.hpp"

namespace graspmap::app {

int run_reporting_failures(const std::function<int()>& command, const std::function<bool()>& speaks) {
  try {
    return command();
  } catch (const Interrupted&) {  // SIGINT/SIGTERM during the preparation
    io::remove_pending_temporaries();
    if (speaks()) std::fprintf(stderr, "graspmap: interrupted; no output was written\n");
    return 3;
  } catch (const std::exception& e) {  // std::bad_alloc too (error_line)
    if (speaks()) std::fprintf(stderr, "graspmap: error: %s\n", error_line(e).c_str());
    return 1;
  }
}

}  // namespace graspmap::app
