// The service's workers: a fixed set of threads fed by one queue per client, taken in turn
// (round-robin), so that one client's burst cannot starve another's. Within a client (an
// address: one host, or every caller behind one proxy) its flows (connections) take turns
// the same way, so that a caller with one call waits for a job of each other flow, not for
// the whole backlog of a neighbour on the same address. Jobs carry a tag (their request) so
// that a cancelled call's queued jobs can be dropped at once.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace terralux::service {

class WorkerPool {
 public:
  // `maxQueue` bounds the jobs queued by trySubmit (unary calls); streams' jobs are bounded
  // by their own windows instead (see submit).
  WorkerPool(int workers, std::size_t maxQueue);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues a job of `client`'s `flow` unless the bounded queue is full or the pool is shut
  // down; false then.
  bool trySubmit(std::function<void()> job, const std::string& client = {},
                 std::uint64_t tag = 0, const std::string& flow = {});
  // Queues a job whose caller bounds how many it has queued (a stream's window); false only
  // when the pool is shut down.
  bool submit(std::function<void()> job, const std::string& client, std::uint64_t tag,
              const std::string& flow = {});
  // Drops the queued jobs with `tag` without running them; how many.
  std::size_t cancel(std::uint64_t tag);
  int workers() const { return static_cast<int>(threads_.size()); }
  std::size_t queued() const;
  int busy() const { return busy_.load(); }
  // Stops taking jobs, drops the queued ones, waits for the running ones.
  void shutdown();

 private:
  struct Job {
    std::function<void()> run;
    std::uint64_t tag = 0;
    bool bounded = false;  // counted in bounded_
  };
  // A client's queued jobs, by flow, and the flows' turn (next first); non-empty ones only.
  struct Client {
    std::map<std::string, std::deque<Job>> flows;
    std::deque<std::string> turn;
  };
  bool push(Job job, const std::string& client, const std::string& flow);
  void loop();
  std::size_t maxQueue_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::map<std::string, Client> queues_;  // guarded by mutex_: clients with jobs only
  std::deque<std::string> turn_;          // guarded by mutex_: clients with jobs, next first
  std::size_t queued_ = 0;        // guarded by mutex_
  std::size_t bounded_ = 0;       // guarded by mutex_: queued jobs from trySubmit
  bool stop_ = false;             // guarded by mutex_
  std::atomic<int> busy_{0};
  std::vector<std::thread> threads_;
};

}  // namespace terralux::service
