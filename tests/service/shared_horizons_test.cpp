// SharedHorizons with scripted leases: what a replica does when the shared cache misses and
// the lease is held by another replica that finishes, or dies, or when no lease store answers.
#include "service/shared_horizons.h"

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <stdexcept>

#include "scratch_dir.h"

namespace terralux::service {
namespace {

using Acquired = WorkLeases::Acquired;
using State = WorkLeases::State;

// Leases that answer what the test says, counting what the caller does with them.
struct ScriptedLeases final : WorkLeases {
  std::function<Acquired()> onAcquire = [] { return Acquired::held; };
  std::function<State()> onState = [] { return State::free; };
  int acquires = 0, releases = 0, marks = 0;
  Acquired acquire(const std::string&) override {
    ++acquires;
    return onAcquire();
  }
  void release(const std::string&) override { ++releases; }
  void markCached(const std::string&) override { ++marks; }
  State state(const std::string&) override { return onState(); }
};

HorizonField horizons(float value) {
  HorizonField h(4, 3, 2);
  for (int k = 0; k < 4; ++k)
    for (float& a : h.plane(k)) a = value;
  return h;
}

class SharedHorizonsTest : public ::testing::Test {
 protected:
  DiskCache disk{test::scratchDir("shared_horizons_") /
                 ::testing::UnitTest::GetInstance()->current_test_info()->name()};
  ScriptedLeases leases;
  SharedHorizons shared{&disk, &leases};
  int computed = 0;
  SharedHorizons::Obtained obtain(float value = 1) {
    return shared.obtain("k", 4, 3, 2, [&] {
      ++computed;
      return horizons(value);
    });
  }
};

TEST_F(SharedHorizonsTest, ComputesOnceUnderItsLeaseThenLoads) {
  EXPECT_FALSE(obtain().from_disk);
  EXPECT_EQ(leases.marks, 1);     // recorded as cached...
  EXPECT_EQ(leases.releases, 1);  // ...and the lease given back
  const auto again = obtain(2);
  EXPECT_TRUE(again.from_disk);
  EXPECT_EQ(again.horizons.at(0, 0, 0), 1.f);
  EXPECT_EQ(computed, 1);
  EXPECT_EQ(leases.acquires, 1);  // a hit takes no lease
  EXPECT_EQ(shared.counts().computed, 1);
  EXPECT_EQ(shared.counts().loaded, 1);
}

TEST_F(SharedHorizonsTest, WaitsForAnotherReplicaThatCachesIt) {
  leases.onAcquire = [] { return Acquired::taken; };
  int polls = 0;
  leases.onState = [&] {
    if (++polls < 3) return State::leased;
    disk.store("k", horizons(7));  // the holder finishes
    return State::cached;
  };
  const auto got = obtain();
  EXPECT_TRUE(got.from_disk);
  EXPECT_EQ(got.horizons.at(2, 1, 1), 7.f);
  EXPECT_EQ(computed, 0);
  EXPECT_EQ(leases.releases, 0);  // it never held the lease
  EXPECT_EQ(shared.counts().waited, 1);
}

TEST_F(SharedHorizonsTest, TakesOverTheLeaseOfAHolderThatDied) {
  int acquires = 0;
  leases.onAcquire = [&] { return ++acquires == 1 ? Acquired::taken : Acquired::held; };
  int polls = 0;
  leases.onState = [&] { return ++polls < 3 ? State::leased : State::free; };  // expired
  EXPECT_FALSE(obtain().from_disk);
  EXPECT_EQ(computed, 1);
  EXPECT_EQ(leases.releases, 1);
  EXPECT_EQ(shared.counts().taken_over, 1);
  EXPECT_TRUE(disk.load("k", 4, 3, 2).has_value());  // and cached for the others
}

// An entry over the disk cache's budget is not stored, so it is not recorded as cached: the
// others would look for its file in vain. The lease is still given back.
TEST(SharedHorizonsOverBudget, AnEntryNotStoredIsNotMarkedCached) {
  DiskCache disk(test::scratchDir("shared_horizons_") / "small", 64);  // bytes: none fits
  ScriptedLeases leases;
  SharedHorizons shared(&disk, &leases);
  EXPECT_FALSE(shared.obtain("k", 4, 3, 2, [] { return horizons(1); }).from_disk);
  EXPECT_FALSE(disk.load("k", 4, 3, 2).has_value());
  EXPECT_EQ(leases.marks, 0);
  EXPECT_EQ(leases.releases, 1);
}

TEST_F(SharedHorizonsTest, AFailedComputationReleasesItsLease) {
  EXPECT_THROW(shared.obtain("k", 4, 3, 2, []() -> HorizonField { throw std::runtime_error("x"); }),
               std::runtime_error);
  EXPECT_EQ(leases.releases, 1);
  EXPECT_EQ(leases.marks, 0);
}

TEST_F(SharedHorizonsTest, ComputesLocallyWhenNoLeaseStoreAnswers) {
  leases.onAcquire = [] { return Acquired::unavailable; };
  EXPECT_FALSE(obtain().from_disk);
  EXPECT_EQ(computed, 1);
  EXPECT_EQ(shared.counts().unshared, 1);
  EXPECT_TRUE(obtain().from_disk);  // still stored for the next
}

// A holder that stays alive (renewing its lease) but never caches the entry: the request
// waits maxWait, then computes it itself, unshared, and stores it.
TEST(SharedHorizonsStuckHolder, IsWaitedForAtMostMaxWait) {
  DiskCache disk(test::scratchDir("shared_horizons_") / "stuck");
  ScriptedLeases leases;
  leases.onAcquire = [] { return Acquired::taken; };
  leases.onState = [] { return State::leased; };
  SharedHorizons shared(&disk, &leases, std::chrono::milliseconds(30));
  int computed = 0;
  const auto got = shared.obtain("k", 4, 3, 2, [&] {
    ++computed;
    return horizons(3);
  });
  EXPECT_FALSE(got.from_disk);
  EXPECT_EQ(computed, 1);
  EXPECT_EQ(shared.counts().unshared, 1);
  EXPECT_EQ(leases.releases, 0);  // it never held the lease
  EXPECT_TRUE(disk.load("k", 4, 3, 2).has_value());
}

TEST(SharedHorizonsWithoutDisk, ComputesEveryTime) {
  SharedHorizons shared;
  int computed = 0;
  const auto compute = [&] {
    ++computed;
    return horizons(1);
  };
  for (int i = 0; i < 2; ++i) EXPECT_FALSE(shared.obtain("", 4, 3, 2, compute).from_disk);
  EXPECT_EQ(computed, 2);
}

}  // namespace
}  // namespace terralux::service
