#include <gtest/gtest.h>

#include <atomic>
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

TEST(ThreadPool, DefaultUsesTheMachinesCores) {
  ThreadPool pool;
  EXPECT_GE(pool.concurrency(), 1);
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
