// Shared by the fuzz targets: a scratch file for parsers that take a path,
// and a loud failure for a broken invariant (libFuzzer reports the abort
// with the input that caused it).
#pragma once

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

namespace graspmap::fuzz {

[[noreturn]] inline void broken(const std::string& what) {
  std::fprintf(stderr, "fuzz invariant broken: %s\n", what.c_str());
  std::abort();
}

// A file in /tmp private to this process, rewritten for every input.
class ScratchFile {
 public:
  explicit ScratchFile(const std::string& ext)
      : path_("/tmp/graspmap-fuzz-" + std::to_string(long(getpid())) + ext) {}
  ~ScratchFile() { std::remove(path_.c_str()); }
  const std::string& write(const std::string& bytes) {
    std::FILE* f = std::fopen(path_.c_str(), "wb");
    if (!f) broken("cannot write the scratch file " + path_);
    if (!bytes.empty() && std::fwrite(bytes.data(), 1, bytes.size(), f) != bytes.size())
      broken("short write to " + path_);
    std::fclose(f);
    return path_;
  }

 private:
  std::string path_;
};

}  // namespace graspmap::fuzz
