// A deterministic parallel loop for the batch calibrator's fast path.
//
// ParallelForChunks(n, threads, f) calls f(c) once for every chunk
// c = 0 .. n-1 on up to `threads` threads (the calling thread is one of
// them); chunks are handed out in order from an atomic counter. Callers
// give every chunk its own output slot and reduce the slots in chunk order
// afterwards, so the result does not depend on the number of threads or on
// the scheduling: the same bits with 1 or 8 threads. A chunk is a fixed
// range of work items (ChunkCount), never "a thread's share".
//
// Threads are started per call (tens of microseconds); callers with little
// work pass threads = 1 or get one chunk and run inline. f must not throw.
#ifndef RADREG_UTIL_PARALLEL_FOR_H_
#define RADREG_UTIL_PARALLEL_FOR_H_

#include <algorithm>
#include <atomic>
#include <cstddef>
#include <thread>
#include <utility>
#include <vector>

#include "util/huge_pages.h"

namespace radreg {

// The most threads a --threads flag accepts (a thread pool of 2^31 threads
// is an overflow, not a request).
inline constexpr int kMaxThreads = 1024;

// Number of chunks of at most `chunk_size` items covering `items`.
inline int ChunkCount(long items, long chunk_size) {
  return static_cast<int>((items + chunk_size - 1) / chunk_size);
}

template <typename F>
void ParallelForChunks(int num_chunks, int threads, F&& f) {
  threads = std::max(1, std::min(threads, num_chunks));
  if (threads == 1) {
    for (int c = 0; c < num_chunks; ++c) f(c);
    return;
  }
  std::atomic<int> next{0};
  auto work = [&]() {
    for (int c = next.fetch_add(1); c < num_chunks; c = next.fetch_add(1)) f(c);
  };
  std::vector<std::thread> pool;
  pool.reserve(threads - 1);
  for (int t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
}

// The threads the loading steps (validation, PrepareCalibrationData) use:
// the machine's cores, at most 8.
inline int LoadingThreads() {
  return static_cast<int>(std::clamp<unsigned>(std::thread::hardware_concurrency(), 1, 8));
}

// Resizes *v to n elements, its fresh pages faulted first on up to
// `threads` threads, each its own range, then value-initialised by the
// resize on this one. The kernel zeroes a page on first touch (on this
// kind of VM ~1 s a GB of system time, BENCHMARKS.md): on one thread that
// was most of a 2·10⁶-plot log's validation. Large vectors also get huge
// pages (AdviseHugePages).
template <typename T, typename Allocator>
void ResizeForWriting(std::vector<T, Allocator>* v, size_t n, int threads) {
  const size_t old = v->size();
  if (n > v->capacity()) v->reserve(n);
  AdviseHugePages(v->data(), v->capacity() * sizeof(T));
  if (n > old) {
    const size_t per_chunk = std::max<size_t>(1, (size_t{1} << 22) / sizeof(T));  // 4 MB
    ParallelForChunks(ChunkCount(static_cast<long>(n - old), static_cast<long>(per_chunk)), threads, [&](int c) {
      const size_t from = old + static_cast<size_t>(c) * per_chunk;
      const size_t to = std::min(n, from + per_chunk);
      PrefaultForWriting(v->data() + from, (to - from) * sizeof(T));
    });
  }
  v->resize(n);
}

// Sorts `keys` by `less` on up to two threads: the two halves are sorted
// on their own threads, then merged from the front on one thread and from
// the back on the other. `less` must be a strict total order on the keys
// (no two keys equal, e.g. the item's index as the last field): the sorted
// order is then unique, so the result is std::sort's, whatever the threads.
// `scratch` (resized to the keys' size; its old contents are lost) may be
// kept by the caller across sorts so that its pages are faulted in once.
template <typename T, typename Less>
void SortDistinctKeys(std::vector<T>* keys, std::vector<T>* scratch, int threads, Less less) {
  const size_t n = keys->size();
  if (threads < 2 || n < (size_t{1} << 15)) {
    std::sort(keys->begin(), keys->end(), less);
    return;
  }
  T* const data = keys->data();
  const size_t half = n / 2;
  {
    std::thread second([&] { std::sort(data + half, data + n, less); });
    std::sort(data, data + half, less);
    second.join();
  }
  std::vector<T>& out = *scratch;
  ResizeForWriting(&out, n, threads);
  const T* const a = data;
  const T* const b = data + half;
  const size_t na = half, nb = n - half;
  const size_t front = n / 2;  // outputs [0, front) from the front, [front, n) from the back
  std::thread back([&] {
    size_t i = na, j = nb;  // one past the next element to take
    for (size_t k = n; k-- > front;) {
      if (j == 0 || (i > 0 && less(b[j - 1], a[i - 1]))) {
        out[k] = a[--i];
      } else {
        out[k] = b[--j];
      }
    }
  });
  size_t i = 0, j = 0;
  for (size_t k = 0; k < front; ++k) {
    if (j == nb || (i < na && less(a[i], b[j]))) {
      out[k] = a[i++];
    } else {
      out[k] = b[j++];
    }
  }
  back.join();
  keys->swap(out);
}

template <typename T, typename Less>
void SortDistinctKeys(std::vector<T>* keys, int threads, Less less) {
  std::vector<T> scratch;
  SortDistinctKeys(keys, &scratch, threads, less);
}

// The order SortDistinctKeys gives, for keys ordered first by a small
// integer bucket(key) in [0, buckets) (a radar's or a target's index) and
// then by the rest of `less`: a stable counting sort by bucket, O(n), and
// a sort of each bucket's keys only if they are not already in order. The
// keys of a log in time order, filled in plot order, are already in order
// by time within every radar and target: no comparison sort at all.
// `less` must be a strict total order consistent with the buckets
// (bucket(a) < bucket(b) implies less(a, b)); `scratch` as above.
template <typename T, typename Bucket, typename Less>
void BucketSortDistinctKeys(std::vector<T>* keys, std::vector<T>* scratch, int buckets, int threads, Bucket bucket,
                            Less less) {
  const size_t n = keys->size();
  std::vector<size_t> start(static_cast<size_t>(buckets) + 1, 0);
  for (const T& k : *keys) ++start[static_cast<size_t>(bucket(k)) + 1];
  for (int b = 0; b < buckets; ++b) start[b + 1] += start[b];
  ResizeForWriting(scratch, n, threads);
  std::vector<size_t> next(start.begin(), start.end() - 1);
  for (const T& k : *keys) (*scratch)[next[static_cast<size_t>(bucket(k))]++] = k;
  keys->swap(*scratch);
  T* const data = keys->data();
  ParallelForChunks(buckets, threads, [&](int b) {
    T* const first = data + start[b];
    T* const last = data + start[b + 1];
    if (!std::is_sorted(first, last, less)) std::sort(first, last, less);
  });
}

}  // namespace radreg

#endif  // RADREG_UTIL_PARALLEL_FOR_H_
