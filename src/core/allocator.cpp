#include "tidesph/core/allocator.hpp"

#include <malloc.h>

namespace tidesph {

void keep_freed_memory() {
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
}

}  // namespace tidesph
