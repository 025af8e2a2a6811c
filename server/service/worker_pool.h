// The service's workers: a fixed set of threads fed by a bounded queue. Jobs of a cancelled
// stream are dropped when they reach the front, so cancelling frees the workers at once.
#pragma once

#include <atomic>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace terralux::service {

class WorkerPool {
 public:
  WorkerPool(int workers, std::size_t maxQueue);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  // Queues a job unless the queue is full or the pool is shut down; false then.
  bool trySubmit(std::function<void()> job);
  int workers() const { return static_cast<int>(threads_.size()); }
  std::size_t queued() const;
  int busy() const { return busy_.load(); }
  // Stops taking jobs, drops the queued ones, waits for the running ones.
  void shutdown();

 private:
  void loop();
  std::size_t maxQueue_;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> queue_;  // guarded by mutex_
  bool stop_ = false;                         // guarded by mutex_
  std::atomic<int> busy_{0};
  std::vector<std::thread> threads_;
};

}  // namespace terralux::service
