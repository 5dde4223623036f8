// The command's heap in transparent huge pages, set up once at the start.
#pragma once

namespace graspmap::app {

// Keeps the arrays below 32 MiB on the heap (reused after they are freed,
// instead of each mapped fresh and returned), reserves 256 MiB at the
// heap's top and advises that span MADV_HUGEPAGE before its first touch.
// On these virtual machines a 4 KiB page's first touch costs about 15 us and
// a 2 MiB page's about 130 us (huge_page_allocator.hpp), and a run's
// surface, maps and documents take thousands of pages. A hint: where the
// heap is not glibc's brk heap (a sanitizer's allocator) or the kernel
// refuses, nothing changes but the cost of those faults.
void keep_heap_in_huge_pages();

}  // namespace graspmap::app
