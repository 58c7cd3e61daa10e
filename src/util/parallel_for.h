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
#include <thread>
#include <vector>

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

}  // namespace radreg

#endif  // RADREG_UTIL_PARALLEL_FOR_H_
