// Long-running processes (containers, monitors) hand freed memory back to the system now
// and then. Their heaps churn: every frame allocates and frees image-sized buffers on
// several threads, and glibc returns only the free space at the top of each arena, so
// free pages in the middle stay resident. Measured in `make soak` (100 frames/s): live heap
// flat over 5 minutes (heaptrack), RSS still rising 31 kB/min; malloc_trim(0) every minute
// returns those pages.
#pragma once

#include <chrono>

namespace zenith::runtime {

// Returns the heap's free pages to the system (glibc's malloc_trim) at most once per
// `period`; a no-op otherwise and on other C libraries. Cheap: call it from a loop.
void ReleaseFreedMemory(std::chrono::seconds period = std::chrono::seconds(60));

}  // namespace zenith::runtime
