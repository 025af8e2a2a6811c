// Horizons obtained once across replicas: from the shared disk cache when it holds them,
// otherwise computed by the one replica that takes the entry's lease while the others wait
// for the file. Without leases (a single server) it is the disk cache as it always was; without
// a disk cache, every call computes.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <string>

#include "engine/horizon.h"
#include "service/disk_cache.h"
#include "service/work_leases.h"

namespace terralux::service {

class SharedHorizons {
 public:
  // disk: the cache (none: nothing is kept); leases: how replicas share its cold entries
  // (none: a LocalLeases, every lease granted); maxWait: the longest a request waits for
  // another holder's entry before computing it itself (counted unshared).
  explicit SharedHorizons(DiskCache* disk = nullptr, WorkLeases* leases = nullptr,
                          std::chrono::milliseconds maxWait = std::chrono::minutes(5))
      : disk_(disk), leases_(leases ? leases : &local_), maxWait_(maxWait) {}
  SharedHorizons(const SharedHorizons&) = delete;
  SharedHorizons& operator=(const SharedHorizons&) = delete;

  // Whether there is a cache to key (callers skip hashing a key otherwise).
  bool cached() const { return disk_ != nullptr; }
  struct Obtained {
    HorizonField horizons;
    bool from_disk = false;
  };
  // The horizons under `key` of that shape: loaded, or computed by `compute` (and stored).
  // Waits while another replica holds the key's lease; takes the lease over once it lapses
  // (its holder died) without the entry being cached. An exception from `compute` releases
  // the lease and propagates.
  Obtained obtain(const std::string& key, int directions, int width, int height,
                  const std::function<HorizonField()>& compute);

  struct Counts {
    long computed = 0;    // horizon computations run by this process
    long loaded = 0;      // entries read from the disk cache instead
    long waited = 0;      // of those, read after waiting for another replica's lease
    long taken_over = 0;  // leases taken after another holder's lapsed without caching
    long unshared = 0;    // computations without a lease: the lease store was unreachable,
                          // or another holder's entry did not come within maxWait
  };
  Counts counts() const;

 private:
  HorizonField computeAndStore(const std::string& key,
                               const std::function<HorizonField()>& compute,
                               bool* stored = nullptr);

  DiskCache* disk_;
  LocalLeases local_;
  WorkLeases* leases_;
  std::chrono::milliseconds maxWait_;
  std::atomic<long> computed_{0}, loaded_{0}, waited_{0}, takenOver_{0}, unshared_{0};
};

}  // namespace terralux::service
