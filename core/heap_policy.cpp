#include "core/heap_policy.hpp"

#include <malloc.h>

#include <climits>

namespace meshlm {

void keep_freed_memory_in_heap() {
  static const bool done = [] {
    // The mmap threshold must come first: setting the trim threshold alone
    // also freezes the mmap threshold at its 128 KiB start, and then every
    // activation is mmapped and unmapped (measured: 1.09M faults a step).
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, INT_MAX);
    // HDF5's deflate filter allocates and frees zlib's state (about 300 KB)
    // for every chunk it writes; slack at the top of the heap keeps it
    // there (writes were 4-6x slower without, bench_large_dataset).
    mallopt(M_TOP_PAD, 16 << 20);
    return true;
  }();
  (void)done;
}

}  // namespace meshlm
