#include "tidesph/core/allocator.hpp"

#include <malloc.h>

namespace tidesph {

void keep_freed_memory() {
  // 32 MiB is the largest mmap threshold glibc documents; where it is refused, the trim
  // threshold is left alone too (setting it alone would pin the mmap threshold at 128 KiB).
  if (mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1) mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

void release_freed_memory() { malloc_trim(0); }

}  // namespace tidesph
