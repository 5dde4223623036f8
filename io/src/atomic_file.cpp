#include "graspmap/io/atomic_file.hpp"

#include <fcntl.h>
#include <limits.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <locale>
#include <stdexcept>
#include <streambuf>
#include <type_traits>

namespace graspmap::io {
namespace {

// The table of pending temporaries. Fixed storage, so that the signal
// handler reads only memory that is never freed; a slot is claimed by CAS
// (free -> writing), filled, then published (writing -> live).
// No initialiser: static storage starts zeroed, every state kFree, so no
// constructor runs at load time. One would touch each slot's page (a slot is
// a page of path), 64 page faults in every library that links this file.
constexpr int kSlots = 64;
enum : int { kFree = 0, kWriting = 1, kLive = 2 };
struct Slot {
  std::atomic<int> state;
  char path[PATH_MAX];
};
static_assert(std::is_trivially_default_constructible_v<Slot>, "zero-initialised, no constructor at load time");
Slot g_slots[kSlots];

int register_temporary(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = kFree;
    if (g_slots[i].state.compare_exchange_strong(expected, kWriting)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(kLive, std::memory_order_release);
      return i;
    }
  }
  return -1;  // table full: the file still works, only a signal would leave it behind
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_slots[slot].state.store(kFree, std::memory_order_release);
}

std::string folder_of(const std::string& path) {
  std::string::size_type slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  std::string::size_type slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

[[noreturn]] void fail(const std::string& what, const std::string& path, int err,
                       const std::string& todo) {
  throw std::runtime_error("cannot " + what + " '" + path + "': " + std::strerror(err) + "; " +
                           todo);
}

std::atomic<unsigned long> g_counter{0};

}  // namespace

// A streambuf over a file descriptor: std::ofstream does not give the
// descriptor back, and commit() needs it for fsync.
class AtomicFile::FdBuf : public std::streambuf {
 public:
  explicit FdBuf(int fd) : fd_(fd) { setp(buf_, buf_ + sizeof buf_); }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    const char* p = pbase();
    while (p < pptr()) {
      ssize_t n = ::write(fd_, p, size_t(pptr() - p));
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        error_ = n < 0 ? errno : EIO;
        return false;
      }
      p += n;
    }
    setp(buf_, buf_ + sizeof buf_);
    return true;
  }
  int fd_;
  int error_ = 0;
  char buf_[1 << 16];
};

AtomicFile::AtomicFile(const std::string& destination) : destination_(destination) {
  if (destination.empty() || destination.back() == '/')
    throw std::runtime_error("cannot write '" + destination +
                             "': not a file name; give the output file's full name");
  const std::string stem = folder_of(destination) + "/." + base_of(destination) + ".tmp." +
                           std::to_string(long(::getpid())) + ".";
  // O_EXCL with a fresh counter: never clobber another writer's temporary.
  for (;;) {
    temporary_ = stem + std::to_string(g_counter.fetch_add(1));
    fd_ = ::open(temporary_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ >= 0) break;
    if (errno == EEXIST) continue;
    fail("create a temporary file in folder '" + folder_of(destination) + "' for", destination,
         errno, "check that the folder exists and is writable");
  }
  slot_ = register_temporary(temporary_);
  buf_.reset(new FdBuf(fd_));
  stream_.reset(new std::ostream(buf_.get()));
  stream_->imbue(std::locale::classic());
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  stream_.reset();
  buf_.reset();
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temporary_.empty()) ::unlink(temporary_.c_str());
  unregister_temporary(slot_);
  slot_ = -1;
}

std::ostream& AtomicFile::stream() { return *stream_; }

void AtomicFile::write(const void* data, std::size_t size) {
  stream_->write(static_cast<const char*>(data), std::streamsize(size));
}

void AtomicFile::commit() {
  if (committed_ || fd_ < 0)
    throw std::runtime_error("cannot write '" + destination_ +
                             "': the file was already committed or discarded (internal error)");
  stream_->flush();
  if (!*stream_) {
    int err = buf_->error() ? buf_->error() : EIO;
    discard();
    fail("write", destination_, err, "check free disk space and permissions");
  }
  if (::fsync(fd_) != 0) {
    int err = errno;
    discard();
    fail("flush to disk", destination_, err, "check the disk and free space");
  }
  int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) {
    int err = errno;
    discard();
    fail("close", destination_, err, "check the disk and free space");
  }
  if (::rename(temporary_.c_str(), destination_.c_str()) != 0) {
    int err = errno;
    discard();
    fail("replace", destination_, err,
         "check that it is not a folder and that its folder is writable");
  }
  committed_ = true;
  unregister_temporary(slot_);
  slot_ = -1;
  // Make the rename itself durable. Some file systems refuse fsync on a
  // folder (EINVAL); the new file is in place either way, so this is best
  // effort and never reported as a failure.
  int dir = ::open(folder_of(destination_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    (void)::fsync(dir);
    ::close(dir);
  }
}

void write_file_atomically(const std::string& path, const std::string& bytes) {
  AtomicFile f(path);
  f.write(bytes.data(), bytes.size());
  f.commit();
}

void remove_pending_temporaries() noexcept {
  for (int i = 0; i < kSlots; ++i)
    if (g_slots[i].state.load(std::memory_order_acquire) == kLive) ::unlink(g_slots[i].path);
}

}  // namespace graspmap::io
