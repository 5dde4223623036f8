// A file's bytes mapped read-only: a large input read once, in order,
// without copying it into fresh memory first (on this project's virtual
// machines a fresh page's first touch is what reading costs most).
#pragma once

#include <cstddef>
#include <string>

namespace graspmap::io {

class MappedFile {
 public:
  // Maps `path`; ok() is false when it cannot be opened or mapped.
  explicit MappedFile(const std::string& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;

  bool ok() const { return ok_; }
  const char* data() const { return data_; }
  size_t size() const { return size_; }

 private:
  const char* data_ = nullptr;
  size_t size_ = 0;
  bool ok_ = false;
};

}  // namespace graspmap::io
