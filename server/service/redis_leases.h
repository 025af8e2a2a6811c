// Work leases in Redis (--redis HOST:PORT), shared by every replica that names the same
// server. A lease is a key set only if absent, with an expiry (SET NX PX), holding this
// process's id; a thread renews the leases held every third of their lifetime, and renewal
// and release compare the holder first (Lua), so that only the holder extends or frees a
// lease. A holder that dies stops renewing: its leases expire and another replica takes
// them. The index of what the shared cache holds is a key per entry.
//
// Redis is coordination only: the horizons stay in the shared --cache-dir. When it cannot be
// reached or does not answer within 250 ms, acquire() answers unavailable (the caller
// computes locally), the failure is logged, and Redis counts as down: no request waits on it
// again. The renewal thread probes it after 1 s, then 2, 4, ... up to 30 s, and the first
// answer brings it back. So a Redis that accepts and never answers delays one call, not every
// tile.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "service/work_leases.h"

struct redisContext;  // hiredis's, kept out of this header
struct redisReply;

namespace terralux::service {

class RedisLeases final : public WorkLeases {
 public:
  // address: HOST:PORT. holder: this process's id in the leases it takes (unique among the
  // replicas: a name and the process id). lease: how long a lease lives unrenewed.
  RedisLeases(const std::string& address, std::string holder,
              std::chrono::milliseconds lease = std::chrono::seconds(5),
              std::string prefix = "terralux:");
  ~RedisLeases() override;
  RedisLeases(const RedisLeases&) = delete;
  RedisLeases& operator=(const RedisLeases&) = delete;

  Acquired acquire(const std::string& key) override;
  void release(const std::string& key) override;
  void markCached(const std::string& key) override;
  State state(const std::string& key) override;

  // Whether the server answers now (for start-up's log line).
  bool reachable();
  // Renewals that found the lease gone or another's (the holder had stalled past expiry).
  int lostLeases() const { return lost_.load(); }
  // Commands that failed (refused, timed out, an error reply): each at most 250 ms of a caller.
  long failures() const { return failures_.load(); }

 private:
  struct Free {
    void operator()(redisContext* c) const;
  };
  using Connection = std::unique_ptr<redisContext, Free>;
  struct ReplyFree {
    void operator()(redisReply* r) const;
  };
  using Reply = std::unique_ptr<redisReply, ReplyFree>;

  // A command on a pooled connection (argv form: no quoting); null when Redis failed or is
  // down (only a `probe` tries a Redis that is down, once its back-off has passed).
  Reply command(const std::vector<std::string>& args, bool probe = false);
  // pooled: an idle one, maybe stale; null: none now.
  Connection connect(bool& pooled, bool probe);
  // Logs, marks Redis down and backs off (doubling the wait only for a failed probe).
  void failed(const char* what, const char* error, bool probe);
  void renewLoop();
  std::string leaseKey(const std::string& key) const { return prefix_ + "lease:" + key; }
  std::string cachedKey(const std::string& key) const { return prefix_ + "cached:" + key; }

  std::string host_;
  int port_ = 0;
  const std::string holder_;
  const std::chrono::milliseconds lease_;
  const std::string prefix_;

  std::mutex poolMutex_;
  std::vector<Connection> idle_;                     // guarded by poolMutex_
  std::chrono::steady_clock::time_point retryAt_{};  // guarded by poolMutex_: no probe before
  std::chrono::milliseconds backoff_{1000};          // guarded by poolMutex_: the next wait
  std::atomic<bool> down_{false};                    // a failure and no success since
  std::chrono::steady_clock::time_point refusalLoggedAt_{};  // guarded by poolMutex_
  std::atomic<long> failures_{0};

  std::mutex heldMutex_;
  std::condition_variable wake_;
  std::set<std::string> held_;  // lease keys held, renewed; guarded by heldMutex_
  bool stopping_ = false;       // guarded by heldMutex_
  std::atomic<int> lost_{0};
  std::thread renewer_;
};

}  // namespace terralux::service
