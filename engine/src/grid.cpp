#include "graspmap/grid.hpp"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <stdexcept>

#include "graspmap/huge_page_allocator.hpp"

namespace graspmap {

OccupancyGrid::OccupancyGrid(double leaf, const GridShape& shape)
    : leaf_(leaf), shape_(shape), wpr_(shape.words_per_row()) {
  // Huge pages asked for before the words' first touch, where the block
  // holds whole ones (huge_page_allocator.hpp: a small page's first touch
  // is what building a grid costs most on this project's virtual machines).
  const size_t n = size_t(wpr_ * shape.rows());
  words_.reserve(n);
  if (n * sizeof(uint64_t) >= huge_pages::kHuge) huge_pages::advise(words_.data(), n * sizeof(uint64_t));
  words_.assign(n, 0u);
}

void OccupancyGrid::set_span(int32_t i0, int32_t i1, int32_t j, int32_t k) {
  int64_t a = 0, b = 0;
  if (!shape_.clip_span(i0, i1, j, k, a, b)) return;
  uint64_t* r = row_mut(int64_t(j) - shape_.min.j, int64_t(k) - shape_.min.k);
  set_row_bits([r](int64_t w) -> uint64_t& { return r[w]; }, a, b);
}

uint64_t OccupancyGrid::count_all() const {
  uint64_t n = 0;
  for (uint64_t w : words_) n += uint64_t(__builtin_popcountll(w));
  return n;
}

}  // namespace graspmap
