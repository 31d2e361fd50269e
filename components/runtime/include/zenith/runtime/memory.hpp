// The heap of a long-running process (a container, a monitor). Every frame allocates and
// frees image-sized buffers on several threads. With glibc's defaults, each free at the
// top of a thread's arena hands the pages back (madvise) and the next frame faults them in
// again: measured at 100 frames/s (camera and localizer), 73,600 page faults a second and
// 1.03 cores busy, 43 % of it in the kernel; with the settings below, no faults and 0.25
// cores. Freed memory is then kept until ReleaseFreedMemory hands it back, once a minute,
// so the resident size follows the working set and does not creep.
#pragma once

#include <chrono>

namespace zenith::runtime {

// Call once at start, before the threads: no trimming on free, buffers up to 32 MB from
// the arenas (not mmap). A no-op on other C libraries.
void TuneHeapForFrames();

// Returns the heap's free pages to the system (glibc's malloc_trim) at most once per
// `period`; a no-op otherwise and on other C libraries. Cheap: call it from a loop.
void ReleaseFreedMemory(std::chrono::seconds period = std::chrono::seconds(60));

}  // namespace zenith::runtime
