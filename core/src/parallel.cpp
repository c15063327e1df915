// The parallel-loop helper on TBB: one task per fixed-size chunk. Chunk boundaries depend only on
// (begin, end, chunk), never on the thread count, so per-chunk results combined in chunk order
// are identical for any number of threads. Replaces a hand-written pool that started threads on
// every call.
#include "labelmesh/core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <memory>

namespace labelmesh::core {

int resolve_threads(int requested) {
  if (requested > 0) return requested;
  return std::max(1, tbb::this_task_arena::max_concurrency());
}

void parallel_for_chunks(std::int64_t begin, std::int64_t end, std::int64_t chunk, int threads,
                         const std::function<void(std::int64_t, std::int64_t, std::int64_t)>& body) {
  if (end <= begin) return;
  chunk = std::max<std::int64_t>(1, chunk);
  const std::int64_t chunks = (end - begin + chunk - 1) / chunk;
  const int workers = static_cast<int>(std::min<std::int64_t>(resolve_threads(threads), chunks));
  auto run_chunk = [&](std::int64_t c) {
    const std::int64_t b = begin + c * chunk;
    body(b, std::min(end, b + chunk), c);
  };
  if (workers <= 1) {
    for (std::int64_t c = 0; c < chunks; ++c) run_chunk(c);
    return;
  }
  auto loop = [&] {
    tbb::parallel_for(
        tbb::blocked_range<std::int64_t>(0, chunks, 1),
        [&](const tbb::blocked_range<std::int64_t>& r) {
          for (std::int64_t c = r.begin(); c != r.end(); ++c) run_chunk(c);
        },
        tbb::simple_partitioner());
  };
  // An explicit count other than the current arena's gets its own arena; 0 or the same count
  // runs in the caller's arena (e.g. the one with_threads set up for the whole run).
  if (threads > 0 && threads != tbb::this_task_arena::max_concurrency()) {
    tbb::task_arena arena(threads);
    arena.execute(loop);
  } else {
    loop();
  }
}

void with_threads(int threads, const std::function<void()>& f) {
  const int hw = std::max(1, tbb::info::default_concurrency());
  const int n = threads > 0 ? threads : hw;
  // The worker pool holds default_concurrency() - 1 threads; raise it for larger counts.
  std::unique_ptr<tbb::global_control> more;
  if (n > hw) more = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, n);
  tbb::task_arena arena(n);
  arena.execute([&] { f(); });
}

}  // namespace labelmesh::core
