// The one helper through which parallel loops go. Work is split into fixed chunks that do not
// depend on the thread count, so anything computed per chunk and combined in chunk order is
// identical for any number of threads.
#pragma once

#include <cstdint>
#include <functional>

namespace labelmesh::core {

// Number of worker threads for a requested count (0 = hardware concurrency, at least 1).
int resolve_threads(int requested);

// Calls body(chunk_begin, chunk_end, chunk_index) for consecutive ranges of [begin, end) of
// `chunk` items each (the last may be shorter), on up to `threads` threads.
void parallel_for_chunks(std::int64_t begin, std::int64_t end, std::int64_t chunk, int threads,
                         const std::function<void(std::int64_t, std::int64_t, std::int64_t)>& body);

}  // namespace labelmesh::core
