// Asks for transparent huge pages on a large allocation that is about to
// be written: tens of thousands of page faults fewer (a hint; ignored
// where unsupported). Used by the plot log readers (io/plot_log.cc,
// io/plot_columns.cc) on their Plot arrays.
#ifndef RADREG_IO_HUGE_PAGES_H_
#define RADREG_IO_HUGE_PAGES_H_

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>

namespace radreg {

inline void AdviseHugePages(void* data, size_t bytes) {
  constexpr uintptr_t kHuge = uintptr_t{1} << 21;
  const uintptr_t begin = (reinterpret_cast<uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
  const uintptr_t end = (reinterpret_cast<uintptr_t>(data) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

}  // namespace radreg

#endif  // RADREG_IO_HUGE_PAGES_H_
