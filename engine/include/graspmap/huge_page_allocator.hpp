// An allocator for a sweep's large output arrays (a candidate's terms): a
// block of 64 KiB or more is its own mapping, 2 MiB aligned, rounded up to
// 2 MiB and advised MADV_HUGEPAGE, so that its first touch faults a few huge
// pages instead of hundreds of small ones. Measured on this project's
// virtual machines (docs/performance.md): a 4 KiB page's first touch costs
// about 15 us, a 2 MiB page's about 130 us, that is 0.25 us per 4 KiB of it;
// on bare metal both are cheap. Smaller blocks come from operator new. The
// rounding costs at most 2 MiB of address space a block, resident once
// touched (the kernel zeroes a huge page whole).
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <memory_resource>
#include <new>

namespace graspmap {

namespace huge_pages {
constexpr size_t kHuge = size_t(1) << 21;
constexpr size_t kMinBytes = size_t(1) << 16;
inline size_t rounded(size_t bytes) { return (bytes + kHuge - 1) & ~(kHuge - 1); }
// Asks for huge pages on the whole 2 MiB pages inside [p, p + n), before
// their first touch (a hint: refused, the pages are small).
inline void advise(void* p, size_t n) {
  const uintptr_t a = (uintptr_t(p) + kHuge - 1) & ~uintptr_t(kHuge - 1);
  const uintptr_t e = (uintptr_t(p) + n) & ~uintptr_t(kHuge - 1);
  if (e > a) madvise(reinterpret_cast<void*>(a), e - a, MADV_HUGEPAGE);
}
// A mapping of rounded(bytes), kHuge aligned: one of rounded + kHuge, less
// its unaligned head and tail.
inline void* map(size_t bytes) {
  const size_t size = rounded(bytes);
  void* m = mmap(nullptr, size + kHuge, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (m == MAP_FAILED) throw std::bad_alloc();
  const uintptr_t base = uintptr_t(m), a = (base + kHuge - 1) & ~uintptr_t(kHuge - 1);
  if (a > base) munmap(m, a - base);
  if (base + kHuge > a) munmap(reinterpret_cast<void*>(a + size), base + kHuge - a);
  advise(reinterpret_cast<void*>(a), size);
  return reinterpret_cast<void*>(a);
}
inline void unmap(void* p, size_t bytes) { munmap(p, rounded(bytes)); }
}  // namespace huge_pages

template <class T>
struct HugePageAllocator {
  using value_type = T;
  HugePageAllocator() = default;
  template <class U>
  HugePageAllocator(const HugePageAllocator<U>&) {}
  T* allocate(size_t n) {
    if (n > SIZE_MAX / sizeof(T)) throw std::bad_alloc();
    const size_t bytes = n * sizeof(T);
    if (bytes < huge_pages::kMinBytes) return static_cast<T*>(::operator new(bytes));
    return static_cast<T*>(huge_pages::map(bytes));
  }
  void deallocate(T* p, size_t n) {
    const size_t bytes = n * sizeof(T);
    if (bytes < huge_pages::kMinBytes)
      ::operator delete(p);
    else
      huge_pages::unmap(p, bytes);
  }
  template <class U>
  bool operator==(const HugePageAllocator<U>&) const {
    return true;
  }
  template <class U>
  bool operator!=(const HugePageAllocator<U>&) const {
    return false;
  }
};

// The same rule as a memory resource: the upstream of a monotonic arena
// whose blocks are many small arrays (SpanTemplates::plan's), so that they
// share huge pages instead of each taking fresh small ones.
class HugePageResource final : public std::pmr::memory_resource {
  void* do_allocate(size_t bytes, size_t align) override {
    if (bytes < huge_pages::kMinBytes) return ::operator new(bytes, std::align_val_t(align));
    return huge_pages::map(bytes);  // 2 MiB aligned: any alignment asked
  }
  void do_deallocate(void* p, size_t bytes, size_t align) override {
    if (bytes < huge_pages::kMinBytes)
      ::operator delete(p, std::align_val_t(align));
    else
      huge_pages::unmap(p, bytes);
  }
  bool do_is_equal(const std::pmr::memory_resource& o) const noexcept override { return this == &o; }
};

inline std::pmr::memory_resource* huge_page_resource() {
  static HugePageResource r;
  return &r;
}

// A monotonic arena over huge_page_resource(), its first block `bytes`.
inline std::unique_ptr<std::pmr::monotonic_buffer_resource> huge_page_arena(size_t bytes) {
  return std::make_unique<std::pmr::monotonic_buffer_resource>(bytes, huge_page_resource());
}

}  // namespace graspmap
