// The generic cache under the geometry cache: single flight, the byte budget as a bound, least
// recently used out first, and entries dropped or replaced while being made.
#include "service/byte_budget_cache.h"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace terralux::service {
namespace {

using Cache = ByteBudgetCache<std::string, int>;

// Makes `key` with `value` and `bytes`, as a user of the cache does.
void make(Cache& cache, const std::string& key, int value, std::size_t bytes) {
  auto claim = cache.claim(key);
  ASSERT_TRUE(claim.promise) << key << " was already cached";
  claim.promise->set_value(value);
  cache.publish(key, claim.ticket, bytes);
}

TEST(ByteBudgetCache, ManyAskingAtOnceMakeOneValue) {
  Cache cache(1000);
  std::atomic<int> makers{0}, sum{0};
  std::vector<std::thread> threads;
  for (int i = 0; i < 16; ++i)
    threads.emplace_back([&] {
      auto claim = cache.claim("tile");
      if (claim.promise) {
        ++makers;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));  // the others pile up
        claim.promise->set_value(7);
        cache.publish("tile", claim.ticket, 10);
      }
      sum += claim.future.get();
    });
  for (auto& t : threads) t.join();
  EXPECT_EQ(makers.load(), 1);
  EXPECT_EQ(sum.load(), 16 * 7);
  EXPECT_EQ(cache.claims(), 1);
  EXPECT_EQ(cache.bytes(), 10u);
}

TEST(ByteBudgetCache, KeepsWithinItsBudgetLeastRecentlyUsedOutFirst) {
  Cache cache(300);
  make(cache, "a", 1, 100);
  make(cache, "b", 2, 100);
  make(cache, "c", 3, 100);
  EXPECT_EQ(cache.bytes(), 300u);
  EXPECT_TRUE(cache.ready("a"));
  cache.claim("a");  // a hit: "a" is now the most recent, "b" the least
  make(cache, "d", 4, 100);
  EXPECT_LE(cache.bytes(), 300u);
  EXPECT_FALSE(cache.ready("b")) << "the least recently used entry stayed";
  EXPECT_EQ(cache.ready("a").value_or(0), 1);
  EXPECT_EQ(cache.ready("c").value_or(0), 3);
  EXPECT_EQ(cache.ready("d").value_or(0), 4);
  // One entry over the whole budget stays alone: its callers hold it anyway.
  make(cache, "big", 5, 1000);
  EXPECT_EQ(cache.bytes(), 1000u);
  EXPECT_EQ(cache.ready("big").value_or(0), 5);
  EXPECT_FALSE(cache.ready("a"));
}

TEST(ByteBudgetCache, AnEntryBeingMadeIsNeitherEvictedNorReady) {
  Cache cache(100);
  auto slow = cache.claim("slow");  // oldest, still being made
  make(cache, "x", 1, 80);
  make(cache, "y", 2, 80);  // over budget: eviction stops at the entry being made
  EXPECT_FALSE(cache.ready("slow"));
  EXPECT_EQ(cache.bytes(), 160u);
  slow.promise->set_value(9);
  EXPECT_EQ(slow.future.get(), 9);
  cache.publish("slow", slow.ticket, 10);  // now counted, and the oldest: evicted first
  EXPECT_LE(cache.bytes(), 100u);
  EXPECT_EQ(cache.ready("y").value_or(0), 2);
}

TEST(ByteBudgetCache, AFailureReachesItsWaitersAndIsNotKept) {
  Cache cache(100);
  auto claim = cache.claim("bad");
  auto waiter = cache.claim("bad");
  ASSERT_FALSE(waiter.promise);
  claim.promise->set_exception(std::make_exception_ptr(std::runtime_error("no")));
  cache.abandon("bad", claim.ticket);
  EXPECT_THROW(waiter.future.get(), std::runtime_error);
  EXPECT_FALSE(cache.ready("bad"));
  EXPECT_TRUE(cache.claim("bad").promise) << "the next request should make it again";
}

TEST(ByteBudgetCache, PublishingAnEntryDroppedMeanwhileCountsNothing) {
  Cache cache(1000);
  auto first = cache.claim("k");
  EXPECT_EQ(cache.dropIf([](const std::string&, bool) { return true; }), 1);
  auto second = cache.claim("k");  // made again, from newer data
  ASSERT_TRUE(second.promise);
  first.promise->set_value(1);
  cache.publish("k", first.ticket, 400);  // the stale making: not counted, not kept
  EXPECT_EQ(cache.bytes(), 0u);
  EXPECT_FALSE(cache.ready("k"));
  second.promise->set_value(2);
  cache.publish("k", second.ticket, 100);
  EXPECT_EQ(cache.bytes(), 100u);
  EXPECT_EQ(cache.ready("k").value_or(0), 2);
}

TEST(ByteBudgetCache, PutReplacesAndCountsTheNewSize) {
  Cache cache(1000);
  make(cache, "level", 1, 300);
  cache.put("level", 2, 200);
  EXPECT_EQ(cache.bytes(), 200u);
  EXPECT_EQ(cache.ready("level").value_or(0), 2);
  // dropIf sees which entries are made.
  auto pending = cache.claim("pending");
  int seenMade = 0, seenPending = 0;
  cache.dropIf([&](const std::string&, bool made) {
    (made ? seenMade : seenPending)++;
    return false;
  });
  EXPECT_EQ(seenMade, 1);
  EXPECT_EQ(seenPending, 1);
  pending.promise->set_value(0);
}

}  // namespace
}  // namespace terralux::service
