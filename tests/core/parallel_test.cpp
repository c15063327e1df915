// core::parallel_for_chunks and core::with_threads (TBB underneath): every chunk runs exactly
// once with the same boundaries for any thread count, exceptions reach the caller, and
// with_threads bounds the concurrency of everything inside it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

#include "labelmesh/core/parallel.h"

namespace labelmesh::core {
namespace {

std::vector<std::array<std::int64_t, 3>> chunks_seen(std::int64_t begin, std::int64_t end, std::int64_t chunk,
                                                     int threads) {
  std::vector<std::array<std::int64_t, 3>> seen;
  std::mutex m;
  parallel_for_chunks(begin, end, chunk, threads, [&](std::int64_t b, std::int64_t e, std::int64_t c) {
    std::lock_guard<std::mutex> lock(m);
    seen.push_back({c, b, e});
  });
  std::sort(seen.begin(), seen.end());
  return seen;
}

TEST(Parallel, ChunksDoNotDependOnTheThreadCount) {
  const auto one = chunks_seen(3, 1003, 7, 1);
  ASSERT_EQ(one.size(), 143u);  // ceil(1000 / 7)
  for (std::size_t c = 0; c < one.size(); ++c) {
    EXPECT_EQ(one[c][0], static_cast<std::int64_t>(c));
    EXPECT_EQ(one[c][1], 3 + 7 * static_cast<std::int64_t>(c));
    EXPECT_EQ(one[c][2], std::min<std::int64_t>(1003, one[c][1] + 7));
  }
  for (int threads : {0, 2, 5}) EXPECT_EQ(chunks_seen(3, 1003, 7, threads), one) << threads;
  with_threads(3, [&] { EXPECT_EQ(chunks_seen(3, 1003, 7, 0), one); });
  EXPECT_TRUE(chunks_seen(5, 5, 4, 2).empty());
  EXPECT_EQ(chunks_seen(0, 3, 0, 2).size(), 3u);  // chunk < 1 is taken as 1
}

TEST(Parallel, ExceptionsReachTheCaller) {
  std::atomic<int> ran{0};
  EXPECT_THROW(parallel_for_chunks(0, 1000, 1, 2,
                                   [&](std::int64_t b, std::int64_t, std::int64_t) {
                                     ++ran;
                                     if (b == 17) throw std::runtime_error("chunk 17");
                                   }),
               std::runtime_error);
  EXPECT_GE(ran.load(), 1);
  EXPECT_THROW(with_threads(2, [] { throw std::logic_error("inside"); }), std::logic_error);
}

TEST(Parallel, WithThreadsSetsTheConcurrency) {
  for (int n : {1, 2, 5}) {
    with_threads(n, [&] {
      EXPECT_EQ(resolve_threads(0), n);
      EXPECT_EQ(resolve_threads(4), 4);
      // Never more threads at once than the arena allows.
      std::atomic<int> active{0}, peak{0};
      parallel_for_chunks(0, 64, 1, 0, [&](std::int64_t, std::int64_t, std::int64_t) {
        const int a = ++active;
        int p = peak.load();
        while (a > p && !peak.compare_exchange_weak(p, a)) {
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
        --active;
      });
      EXPECT_LE(peak.load(), n);
      EXPECT_GE(peak.load(), 1);
    });
  }
  EXPECT_GE(resolve_threads(0), 1);
}

}  // namespace
}  // namespace labelmesh::core
