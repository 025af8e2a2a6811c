#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "engine/executor.h"

namespace terralux {
namespace {

// Every index is visited exactly once, also across repeated calls on the same pool.
TEST(ThreadPool, VisitsEveryIndexOnce) {
  ThreadPool pool(4);
  for (std::size_t n : {0u, 1u, 7u, 1000u, 100003u}) {
    std::vector<std::atomic<int>> hits(n);
    pool.parallelFor(n, [&](std::size_t b, std::size_t e) {
      for (std::size_t i = b; i < e; ++i) hits[i].fetch_add(1);
    });
    for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "n=" << n << " i=" << i;
  }
}

// Chunks shrink as the loop ends (guided): few hand-outs, and a last one small enough that
// no thread is left long alone with it.
TEST(ThreadPool, ChunksShrinkTowardsTheEnd) {
  ThreadPool pool(2);
  const std::size_t n = 100003;
  std::mutex m;
  std::vector<std::pair<std::size_t, std::size_t>> chunks;
  pool.parallelFor(n, [&](std::size_t b, std::size_t e) {
    std::lock_guard lock(m);
    chunks.emplace_back(b, e);
  });
  std::sort(chunks.begin(), chunks.end());
  ASSERT_FALSE(chunks.empty());
  EXPECT_EQ(chunks.back().second, n);
  EXPECT_LE(chunks.size(), 32u);                                      // few hand-outs
  EXPECT_GE(chunks.front().second - chunks.front().first, n / 10);    // large at first
  EXPECT_LE(chunks.back().second - chunks.back().first, n / 64 + 1);  // small at the end
}

// True when `parties` chunks of one parallelFor are all running at the same moment: each
// chunk waits (at most `patience`, so that a serial executor fails instead of hanging) until
// all have arrived. With n = parties the pool hands out chunks of one index, and a thread takes
// another only after its first has returned, so they meet only if `parties` threads run them.
bool chunksMeet(Executor& ex, int parties,
                std::chrono::milliseconds patience = std::chrono::seconds(10)) {
  std::mutex m;
  std::condition_variable arrived;
  int count = 0, calls = 0;
  bool met = true;
  ex.parallelFor(static_cast<std::size_t>(parties), [&](std::size_t, std::size_t) {
    std::unique_lock lock(m);
    ++calls;
    ++count;
    arrived.notify_all();
    if (!arrived.wait_for(lock, patience, [&] { return count >= parties; })) {
      met = false;
      count = parties;  // the others need not wait out their patience as well
      arrived.notify_all();
    }
  });
  return met && calls == parties;
}

// Two chunks of one loop run at once on a 2-thread pool (a serial pool would run them one
// after the other and never meet); the inline executor, serial by design, does not.
TEST(ThreadPool, TwoThreadsRunTwoChunksAtOnce) {
  ThreadPool pool(2);
  EXPECT_EQ(pool.concurrency(), 2);
  EXPECT_TRUE(chunksMeet(pool, 2));
  InlineExecutor serial;
  EXPECT_FALSE(chunksMeet(serial, 2, std::chrono::milliseconds(100)));
}

// The default pool has one thread per core (std::thread::hardware_concurrency, 1 when it is
// unknown) and all of them run one loop's chunks at the same time.
TEST(ThreadPool, DefaultUsesTheMachinesCores) {
  ThreadPool pool;
  const int cores = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  EXPECT_EQ(pool.concurrency(), cores);
  EXPECT_TRUE(chunksMeet(pool, cores));
}

}  // namespace
}  // namespace terralux

namespace terralux {
namespace {

// The service's workers share one pool: loops started from several threads at once must each
// cover their own range exactly once (before, a second caller overwrote the first's state).
TEST(ThreadPool, LoopsFromSeveralThreadsAtOnceStaySeparate) {
  ThreadPool pool(2);
  std::vector<std::thread> callers;
  std::atomic<int> wrong{0};
  for (int t = 0; t < 4; ++t)
    callers.emplace_back([&, t] {
      for (int round = 0; round < 50; ++round) {
        const std::size_t n = 1000 + 37 * t + round;
        std::vector<std::atomic<int>> hits(n);
        pool.parallelFor(n, [&](std::size_t b, std::size_t e) {
          for (std::size_t i = b; i < e; ++i) hits[i].fetch_add(1);
        });
        for (auto& h : hits)
          if (h.load() != 1) ++wrong;
      }
    });
  for (auto& c : callers) c.join();
  EXPECT_EQ(wrong.load(), 0);
}

}  // namespace
}  // namespace terralux
