#include "service/shared_horizons.h"

#include <algorithm>
#include <chrono>
#include <thread>

namespace terralux::service {

SharedHorizons::Counts SharedHorizons::counts() const {
  return {computed_.load(), loaded_.load(), waited_.load(), takenOver_.load(), unshared_.load()};
}

HorizonField SharedHorizons::computeAndStore(const std::string& key,
                                             const std::function<HorizonField()>& compute,
                                             bool* stored) {
  HorizonField h = compute();
  ++computed_;
  const bool kept = disk_ && disk_->store(key, h);
  if (stored) *stored = kept;
  return h;
}

SharedHorizons::Obtained SharedHorizons::obtain(const std::string& key, int directions, int width,
                                                int height,
                                                const std::function<HorizonField()>& compute) {
  if (!disk_) return {computeAndStore(key, compute), false};
  if (auto h = disk_->load(key, directions, width, height)) {
    ++loaded_;
    return {std::move(*h), true};
  }
  bool sawHolder = false;  // another replica held the lease while this one waited
  std::chrono::steady_clock::time_point waitingSince;
  auto backoff = std::chrono::milliseconds(2);
  for (;;) {
    switch (leases_->acquire(key)) {
      case WorkLeases::Acquired::unavailable:
        ++unshared_;
        return {computeAndStore(key, compute), false};
      case WorkLeases::Acquired::held: {
        try {  // whatever throws (a load's allocation too) releases the lease
          // The holder before may have cached it between the miss above and this lease.
          if (auto h = disk_->load(key, directions, width, height)) {
            leases_->release(key);
            ++loaded_;
            if (sawHolder) ++waited_;
            return {std::move(*h), true};
          }
          if (sawHolder) ++takenOver_;
          bool stored = false;
          HorizonField h = computeAndStore(key, compute, &stored);
          // Before the release: waiters see it cached, not free. Not stored (over the disk
          // budget, a failed write): not recorded as cached either.
          if (stored) leases_->markCached(key);
          leases_->release(key);
          return {std::move(h), false};
        } catch (...) {
          leases_->release(key);
          throw;
        }
      }
      case WorkLeases::Acquired::taken:
        break;
    }
    // Another replica computes it: poll, a little less often each time, until it is cached
    // or its lease is gone (released, or expired with its holder).
    // A live holder renews its lease even if its computation is stuck (a read that never
    // returns): past maxWait this one computes without a lease rather than wait for ever.
    if (!sawHolder) waitingSince = std::chrono::steady_clock::now();
    sawHolder = true;
    WorkLeases::State s = WorkLeases::State::leased;
    while (s == WorkLeases::State::leased) {
      if (std::chrono::steady_clock::now() - waitingSince > maxWait_) {
        ++unshared_;
        return {computeAndStore(key, compute), false};
      }
      std::this_thread::sleep_for(backoff);
      backoff = std::min(backoff * 2, std::chrono::milliseconds(50));
      s = leases_->state(key);
    }
    if (auto h = disk_->load(key, directions, width, height)) {
      ++loaded_;
      ++waited_;
      return {std::move(*h), true};
    }
    // Not cached (evicted, or the holder died or failed): take the lease, or wait again.
  }
}

}  // namespace terralux::service
