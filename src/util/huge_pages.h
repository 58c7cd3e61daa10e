// Asks for transparent huge pages on a large allocation that is about to
// be written: tens of thousands of page faults fewer (a hint; ignored
// where unsupported). Used by the plot log readers (io/plot_log.cc,
// io/plot_columns.cc) on their Plot arrays and by ResizeForWriting
// (util/parallel_for.h).
#ifndef RADREG_UTIL_HUGE_PAGES_H_
#define RADREG_UTIL_HUGE_PAGES_H_

#include <sys/mman.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>

namespace radreg {

inline void AdviseHugePages(void* data, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{1} << 21;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

// Maps the pages of [data, data + bytes) of an allocation, zeroed, ready
// for writing (MADV_POPULATE_WRITE, Linux 5.14; a hint, ignored where
// unsupported): the kernel's zeroing done by the calling thread, so that
// threads pre-faulting their own ranges share it.
inline void PrefaultForWriting(void* data, size_t bytes) {
#ifdef MADV_POPULATE_WRITE
  const uintptr_t page = static_cast<uintptr_t>(::sysconf(_SC_PAGESIZE));
  const uintptr_t begin = reinterpret_cast<uintptr_t>(data) & ~(page - 1);
  const uintptr_t end = reinterpret_cast<uintptr_t>(data) + bytes;
  if (bytes > 0) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_POPULATE_WRITE);
#endif
}

}  // namespace radreg

#endif  // RADREG_UTIL_HUGE_PAGES_H_
