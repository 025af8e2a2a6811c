// Holds every worker of a WorkerPool with jobs of the test's own until it lets them go: what
// a server does with calls while no worker is free (refused at once, queued, dropped).
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "service/worker_pool.h"

namespace terralux::service {

class WorkerGate {
 public:
  // Returns once every worker runs a gate job (`held()` says whether they all did in 1 s).
  explicit WorkerGate(WorkerPool& pool) : pool_(pool) {
    for (int i = 0; i < pool.workers(); ++i)
      pool.submit(
          [this] {
            std::unique_lock lock(mutex_);
            opened_.wait(lock, [&] { return open_; });
          },
          "gate", 0);
    for (int i = 0; i < 200 && pool.busy() < pool.workers(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  ~WorkerGate() { open(); }
  WorkerGate(const WorkerGate&) = delete;
  WorkerGate& operator=(const WorkerGate&) = delete;

  bool held() const { return pool_.busy() == pool_.workers(); }
  void open() {
    {
      std::lock_guard lock(mutex_);
      open_ = true;
    }
    opened_.notify_all();
  }

 private:
  WorkerPool& pool_;
  std::mutex mutex_;
  std::condition_variable opened_;
  bool open_ = false;  // guarded by mutex_
};

}  // namespace terralux::service
