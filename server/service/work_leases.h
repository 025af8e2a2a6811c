// Leases on work that replicas share: a replica about to compute a cold entry of the shared
// disk cache takes the entry's lease first, so that replicas asked for it at once compute it
// once; the others wait until it is cached. A lease is held while its holder lives (it is
// renewed) and freed by expiry when the holder dies. One interface, two implementations:
// LocalLeases (a single server: every lease granted, nothing shared) and RedisLeases.
#pragma once

#include <string>

namespace terralux::service {

class WorkLeases {
 public:
  virtual ~WorkLeases() = default;

  enum class Acquired {
    held,         // this process holds the lease until release() (renewed meanwhile)
    taken,        // another holder has it: wait for its entry (state())
    unavailable,  // no coordination now (the store is unreachable): compute locally
  };
  // Takes the lease of `key` if nobody holds it.
  virtual Acquired acquire(const std::string& key) = 0;
  // Gives up a lease this process holds; one it no longer holds (expired, taken by another)
  // is left alone.
  virtual void release(const std::string& key) = 0;
  // Records that the shared cache holds `key`'s entry (before its lease is released).
  virtual void markCached(const std::string& key) = 0;

  enum class State {
    free,         // neither leased nor recorded as cached: acquire() it
    leased,       // being computed by a holder
    cached,       // recorded as cached (the file may since have been evicted)
    unavailable,  // no coordination now
  };
  virtual State state(const std::string& key) = 0;
};

// A single server: every lease is granted and nothing is recorded; the disk cache and the
// in-process single flight do what they always did.
class LocalLeases final : public WorkLeases {
 public:
  Acquired acquire(const std::string&) override { return Acquired::held; }
  void release(const std::string&) override {}
  void markCached(const std::string&) override {}
  State state(const std::string&) override { return State::free; }
};

}  // namespace terralux::service
