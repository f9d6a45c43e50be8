// scaffold — graph engine. SPDX-License-Identifier: MIT
#include "graph/heap.h"

#include <malloc.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>

namespace scaffold::graph {

void keep_heap_in_huge_pages() {
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  mallopt(M_ARENA_MAX, 1);
  const long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  const size_t memory = pages > 0 && page > 0 ? size_t(pages) * size_t(page) : 0;
  const size_t reserve = std::min(size_t(768) << 20, memory / 16);  // under M_TRIM_THRESHOLD, so it is not given back
  if (reserve < (size_t(16) << 20)) return;
  char* p = static_cast<char*>(std::malloc(reserve));
  if (!p) return;
  const uintptr_t huge = uintptr_t(2) << 20, at = reinterpret_cast<uintptr_t>(p);
  const uintptr_t lo = (at + huge - 1) & ~(huge - 1), hi = (at + reserve) & ~(huge - 1);
  if (hi > lo) madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
  std::free(p);
}

}  // namespace scaffold::graph
