// The parallel-loop helper: fixed-size chunks handed out to worker threads through an atomic
// counter. Chunk boundaries depend only on (begin, end, chunk), never on the thread count, so
// per-chunk results combined in chunk order are identical for any number of threads.
#include "labelmesh/core/parallel.h"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace labelmesh::core {

int resolve_threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

void parallel_for_chunks(std::int64_t begin, std::int64_t end, std::int64_t chunk, int threads,
                         const std::function<void(std::int64_t, std::int64_t, std::int64_t)>& body) {
  if (end <= begin) return;
  chunk = std::max<std::int64_t>(1, chunk);
  const std::int64_t chunks = (end - begin + chunk - 1) / chunk;
  const int workers = static_cast<int>(std::min<std::int64_t>(resolve_threads(threads), chunks));
  std::atomic<std::int64_t> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto run = [&] {
    for (;;) {
      const std::int64_t c = next.fetch_add(1);
      if (c >= chunks) return;
      const std::int64_t b = begin + c * chunk;
      try {
        body(b, std::min(end, b + chunk), c);
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        next.store(chunks);
      }
    }
  };
  if (workers <= 1) {
    run();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(workers - 1);
    for (int i = 1; i < workers; ++i) pool.emplace_back(run);
    run();
    for (auto& t : pool) t.join();
  }
  if (error) std::rethrow_exception(error);
}

}  // namespace labelmesh::core
