#include "core/heap_tuning.hpp"

#include <malloc.h>

#include <cstdlib>

namespace meshlm {

bool keep_freed_memory() {
  if (std::getenv("MALLOC_MMAP_THRESHOLD_") || std::getenv("MALLOC_TRIM_THRESHOLD_")) return false;
  // 32 MB is the largest threshold glibc takes on 64-bit (HEAP_MAX / 2); a
  // larger value is refused and would leave the dynamic default.
  const bool mmap_set = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
  const bool trim_set = mallopt(M_TRIM_THRESHOLD, 1 << 30) == 1;
  return mmap_set && trim_set;
}

}  // namespace meshlm
