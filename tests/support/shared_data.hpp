// The real inputs in ../shared/data (never copied into the repository):
// where they are, and a skip with a clear message when they are absent.
// GRASPMAP_SHARED_DATA is ../shared/data relative to the repository (a
// build-time path); the environment variable GRASPMAP_TEST_SHARED_DATA points
// elsewhere (a path that does not exist shows the real-data tests skipping).
#pragma once

#include <sys/stat.h>

#include <cstdlib>
#include <string>

namespace graspmap::test {

inline std::string shared_root() {
  const char* e = std::getenv("GRASPMAP_TEST_SHARED_DATA");
  return e && *e ? std::string(e) : std::string(GRASPMAP_SHARED_DATA);
}
inline bool have_shared(const std::string& rel) {
  struct stat st;
  return stat((shared_root() + "/" + rel).c_str(), &st) == 0;
}
inline std::string shared(const std::string& rel) { return shared_root() + "/" + rel; }

}  // namespace graspmap::test

// In a TEST body: skip it, saying which file is missing and where it was looked for.
#define REQUIRE_SHARED(rel)                                                                \
  if (!graspmap::test::have_shared(rel))                                                   \
  GTEST_SKIP() << "shared data " << (rel) << " not found under " << graspmap::test::shared_root() \
               << " (../shared/data is absent): real-data test skipped"
