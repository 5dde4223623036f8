#include "huge_page_heap.hpp"

#include <malloc.h>
#include <unistd.h>

#include <cstdint>
#include <cstdlib>

#include "graspmap/huge_page_allocator.hpp"

namespace graspmap::app {

namespace {
constexpr size_t kMb = size_t(1) << 20;
constexpr int kMmapThreshold = int(32 * kMb);  // glibc's largest
constexpr int kTopPad = int(256 * kMb);        // address space; resident only once touched
}  // namespace

void keep_heap_in_huge_pages() {
  char* const start = static_cast<char*>(sbrk(0));
  if (start == reinterpret_cast<char*>(-1)) return;
  // A heap that never shrinks below the pad, so that the advised span stays
  // one mapping.
  if (!mallopt(M_MMAP_THRESHOLD, kMmapThreshold) || !mallopt(M_TOP_PAD, kTopPad) ||
      !mallopt(M_TRIM_THRESHOLD, 2 * kTopPad))
    return;
  // A block larger than the heap's free top grows it by the block and the
  // pad; the block starts in that top, below the old break, and so does
  // the advised span (volatile: a block only freed again is otherwise
  // never allocated).
  constexpr size_t kGrow = 16 * kMb;
  char* volatile grow = static_cast<char*>(std::malloc(kGrow));
  // Addresses as integers: the span is advised after the block is freed.
  const uintptr_t from = reinterpret_cast<uintptr_t>(static_cast<char*>(grow));
  const uintptr_t lo = reinterpret_cast<uintptr_t>(start), end = reinterpret_cast<uintptr_t>(sbrk(0));
  const bool on_heap = from && end > lo && from + kGrow <= end && from + kGrow > lo;
  std::free(grow);
  if (on_heap) huge_pages::advise(reinterpret_cast<void*>(from), size_t(end - from));
}

}  // namespace graspmap::app
