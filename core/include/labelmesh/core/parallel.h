// The one helper through which parallel loops go (TBB underneath). Work is split into fixed
// chunks that do not depend on the thread count, so anything computed per chunk and combined in
// chunk order is identical for any number of threads.
#pragma once

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

namespace labelmesh::core {

// Number of worker threads for a requested count: `requested` when > 0, otherwise the
// concurrency of the current TBB arena (inside with_threads(n, ...) that is n; outside it is all
// hardware threads), at least 1.
int resolve_threads(int requested);

// Calls body(chunk_begin, chunk_end, chunk_index) for consecutive ranges of [begin, end) of
// `chunk` items each (the last may be shorter), on up to `threads` threads (0 = the current
// arena's concurrency). One TBB task per chunk (tbb::parallel_for over chunk indices with the
// simple_partitioner): chunk boundaries never depend on the thread count. The first exception a
// body throws is rethrown here after the other chunks are cancelled.
void parallel_for_chunks(std::int64_t begin, std::int64_t end, std::int64_t chunk, int threads,
                         const std::function<void(std::int64_t, std::int64_t, std::int64_t)>& body);

// The lists a parallel_for_chunks loop filled per chunk, joined in chunk order: what one pass in
// order would have appended. Each chunk's list is freed as it is taken.
template <class T>
std::vector<T> join_chunks(std::vector<std::vector<T>>& parts) {
  std::size_t total = 0;
  for (const auto& p : parts) total += p.size();
  std::vector<T> all;
  all.reserve(total);
  for (auto& p : parts) {
    all.insert(all.end(), p.begin(), p.end());
    std::vector<T>().swap(p);
  }
  return all;
}

// Runs `f` inside a TBB task arena of `threads` threads (0 = all hardware threads), so every
// parallel loop in it (ours and TBB's) uses at most that many. Counts above the hardware
// concurrency are honoured too (the TBB worker pool is raised for the call), so results can be
// checked for 5 threads on a 2-core machine. Exceptions from `f` propagate.
void with_threads(int threads, const std::function<void()>& f);

}  // namespace labelmesh::core
