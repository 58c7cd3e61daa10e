// An allocator for the fast path's large arrays of per-pair records
// (batch/reduced/pairwise_normal_equations.h), which a parallel loop fills:
//  - resize() default-initialises (no value-initialising pass): the loop
//    that fills the array is the first to touch its pages, on every thread,
//    instead of one thread zeroing 300 MB (10^6 pairs) first;
//  - arrays of 4 MiB and more are 2 MiB-aligned and advised to the kernel
//    as transparent huge pages (madvise MADV_HUGEPAGE; Debian's default THP
//    mode is "madvise"): 512x fewer page faults. The advice is only advice:
//    without THP the memory is ordinary pages and nothing else changes.
// Values are never read before they are written (the loop writes every
// element), so default-initialisation changes no result.
#ifndef RADREG_UTIL_BULK_ALLOCATOR_H_
#define RADREG_UTIL_BULK_ALLOCATOR_H_

#include <cstddef>
#include <cstdlib>
#include <memory>
#include <new>
#include <type_traits>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace radreg {

template <class T>
struct BulkAllocator {
  using value_type = T;
  static constexpr std::size_t kHugePage = std::size_t{2} << 20;
  static constexpr std::size_t kHugeThreshold = std::size_t{4} << 20;

  BulkAllocator() = default;
  template <class U>
  BulkAllocator(const BulkAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    const std::size_t bytes = n * sizeof(T);
    if (bytes < kHugeThreshold || alignof(T) > kHugePage) return std::allocator<T>{}.allocate(n);
    const std::size_t rounded = (bytes + kHugePage - 1) / kHugePage * kHugePage;
    void* p = std::aligned_alloc(kHugePage, rounded);
    if (p == nullptr) throw std::bad_alloc();
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    madvise(p, rounded, MADV_HUGEPAGE);  // advice: failure leaves ordinary pages
#endif
    return static_cast<T*>(p);
  }
  void deallocate(T* p, std::size_t n) noexcept {
    if (n * sizeof(T) < kHugeThreshold || alignof(T) > kHugePage) {
      std::allocator<T>{}.deallocate(p, n);
    } else {
      std::free(p);
    }
  }
  // Default-initialisation for resize(n); everything else as std::allocator.
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
  }

  template <class U>
  bool operator==(const BulkAllocator<U>&) const noexcept {
    return true;
  }
  template <class U>
  bool operator!=(const BulkAllocator<U>&) const noexcept {
    return false;
  }
};

}  // namespace radreg

#endif  // RADREG_UTIL_BULK_ALLOCATOR_H_
