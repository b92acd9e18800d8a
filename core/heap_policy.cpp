#include "core/heap_policy.hpp"

#include <malloc.h>

#include <climits>
#include <cstdlib>
#include <cstring>

namespace meshlm {

bool environment_sets_malloc() {
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  return std::getenv("MALLOC_MMAP_THRESHOLD_") || std::getenv("MALLOC_TRIM_THRESHOLD_") ||
         std::getenv("MALLOC_TOP_PAD_") || std::getenv("MALLOC_MMAP_MAX_") ||
         (tunables && std::strstr(tunables, "glibc.malloc."));
}

bool keep_freed_memory_in_heap() {
  // Set on every call (mallopt is cheap), so that a process that changed
  // the settings since gets them back.
  if (environment_sets_malloc()) return false;
  // The mmap threshold must come first: setting the trim threshold alone
  // also freezes the mmap threshold at its 128 KiB start, and then every
  // activation is mmapped and unmapped (measured: 1.09M faults a step).
  const bool mmap_set = mallopt(M_MMAP_THRESHOLD, 32 << 20) == 1;
  const bool trim_set = mallopt(M_TRIM_THRESHOLD, INT_MAX) == 1;
  // Blocks above that ceiling (opt-125m's FFN activations at T = 4096 are
  // 50 MB) from the heap too: mmap only where a thread's arena cannot hold
  // them. The T = 4096 step went 13.4-13.7 -> 11.8-11.9 s.
  const bool mmap_max_set = mallopt(M_MMAP_MAX, 0) == 1;
  // HDF5's deflate filter allocates and frees zlib's state (about 300 KB)
  // for every chunk it writes; slack at the heap's top keeps it there
  // (dataset writes were 4-6x slower without, bench_large_dataset).
  const bool pad_set = mallopt(M_TOP_PAD, 16 << 20) == 1;
  return mmap_set && trim_set && mmap_max_set && pad_set;
}

}  // namespace meshlm
