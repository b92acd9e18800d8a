// The one thread pool of the torch-free commands: independent items handed
// out one at a time to a fixed number of threads.
#pragma once

#include <cstddef>
#include <functional>

namespace meshlm {

// Calls body(i) for every i in [0, count) on `threads` threads (0: one per
// core; never more than count). Each thread takes the next index when it is
// free, so uneven items balance. If a body throws, the remaining indices are
// skipped and the first exception is rethrown here after all threads joined.
void parallel_for(std::size_t count, int threads, const std::function<void(std::size_t)>& body);

}  // namespace meshlm
