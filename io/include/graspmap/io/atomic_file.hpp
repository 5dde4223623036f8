// Output files that are either complete or untouched (outputs.md, "Exit status").
//
// Bytes go to a temporary file in the destination's own folder (a rename is
// only atomic within one file system); commit() flushes, fsyncs, renames onto
// the destination and fsyncs the folder. Without commit() the destructor
// removes the temporary, so an exception or an early return leaves the old
// file (or none) in place. Live temporaries are also kept in a process-wide
// table that a signal handler can empty with remove_pending_temporaries().
#pragma once

#include <cstddef>
#include <memory>
#include <ostream>
#include <string>

namespace graspmap::io {

class AtomicFile {
 public:
  // Creates the temporary now; throws std::runtime_error when it cannot.
  explicit AtomicFile(const std::string& destination);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Buffered stream onto the temporary (classic "C" locale). A write error
  // sets badbit here and is reported by commit().
  std::ostream& stream();
  void write(const void* data, std::size_t size);

  // Makes the written bytes the destination's content. Throws
  // std::runtime_error on any failure, leaving the destination untouched.
  void commit();

  const std::string& destination() const { return destination_; }
  const std::string& temporary() const { return temporary_; }

 private:
  class FdBuf;
  void discard() noexcept;

  std::string destination_, temporary_;
  int fd_ = -1;
  int slot_ = -1;  // index in the table of pending temporaries, or -1
  bool committed_ = false;
  std::unique_ptr<FdBuf> buf_;
  std::unique_ptr<std::ostream> stream_;
};

// Replaces `path` with `bytes` through an AtomicFile.
void write_file_atomically(const std::string& path, const std::string& bytes);

// Unlinks every temporary not yet committed or discarded. Uses only atomics
// and unlink(2) on preallocated C strings, so a SIGINT/SIGTERM handler may
// call it. A later commit() of such a file then fails.
void remove_pending_temporaries() noexcept;

}  // namespace graspmap::io
