#include "zenith/runtime/memory.hpp"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <atomic>

namespace zenith::runtime {

void TuneHeapForFrames() {
#if defined(__GLIBC__)
  // Fixed values also turn off glibc's dynamic thresholds, which move with every free.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 256 << 20);
#endif
}

void ReleaseFreedMemory(std::chrono::seconds period) {
  using Clock = std::chrono::steady_clock;
  static std::atomic<Clock::rep> next{0};
  const Clock::rep now = Clock::now().time_since_epoch().count();
  Clock::rep due = next.load();
  if (now < due) return;
  const Clock::rep after = now + std::chrono::duration_cast<Clock::duration>(period).count();
  if (!next.compare_exchange_strong(due, after)) return;  // another thread does it
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

}  // namespace zenith::runtime
