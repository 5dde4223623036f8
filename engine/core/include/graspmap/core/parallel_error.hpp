// Exceptions and OpenMP parallel regions.
//
// An exception that leaves a parallel region, or one of its threads, calls
// std::terminate: a failed allocation while building span templates
// aborted the whole program instead of exiting 1 with one line. Every
// region of the engine that may throw (an allocation, a plugin's message)
// runs its work through a ParallelError: the exception with the lowest work
// index is kept (the same one whatever the thread count), the later
// iterations see skips() and skip their work (every thread still meets
// every worksharing construct, so no barrier waits forever), and rethrow()
// after the region throws it on the calling thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <exception>
#include <mutex>
#include <new>

namespace graspmap {

class ParallelError {
 public:
  // Runs f(), capturing what it throws as the failure of work item `index`.
  template <class F>
  void run(int64_t index, F&& f) noexcept {
    try {
      f();
    } catch (...) {
      capture(index, std::current_exception());
    }
  }
  void capture(int64_t index, std::exception_ptr e) noexcept {
    std::lock_guard<std::mutex> lock(m_);  // taken only on a failure
    if (!e_ || index < first_.load(std::memory_order_relaxed)) {
      e_ = e;
      first_.store(index, std::memory_order_relaxed);
    }
  }
  bool failed() const { return first_.load(std::memory_order_relaxed) != INT64_MAX; }
  // Whether item `index` may be skipped: it comes after a failure. Items
  // before the first failure still run, so that the one kept is the lowest
  // failing index of the whole range, whatever the threads' order.
  bool skips(int64_t index) const { return index > first_.load(std::memory_order_relaxed); }
  // Throws the kept exception, if any (outside the region).
  void rethrow() const {
    if (e_) std::rethrow_exception(e_);
  }

 private:
  std::atomic<int64_t> first_{INT64_MAX};
  std::mutex m_;
  std::exception_ptr e_;
};

// Test-only fault injection, compiled in and off unless the environment
// variable GRASPMAP_TEST_FAULT names the point: a test makes an allocation
// fail where no budget can be made to (inside a parallel region) and checks
// the command's one line and exit 1. Read once per process.
bool test_fault(const char* point);

}  // namespace graspmap
