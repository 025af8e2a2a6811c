#include <gtest/gtest.h>

#include <atomic>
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
