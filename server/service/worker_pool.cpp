#include "service/worker_pool.h"

#include <algorithm>

namespace terralux::service {

WorkerPool::WorkerPool(int workers, std::size_t maxQueue) : maxQueue_(maxQueue) {
  if (workers < 1) workers = std::max(1u, std::thread::hardware_concurrency());
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { loop(); });
}

WorkerPool::~WorkerPool() { shutdown(); }

bool WorkerPool::push(Job job, const std::string& client) {
  {
    std::lock_guard lock(mutex_);
    if (stop_ || (job.bounded && bounded_ >= maxQueue_)) return false;
    auto& q = queues_[client];
    if (q.empty()) turn_.push_back(client);
    bounded_ += job.bounded;
    ++queued_;
    q.push_back(std::move(job));
  }
  wake_.notify_one();
  return true;
}

bool WorkerPool::trySubmit(std::function<void()> job, const std::string& client,
                           std::uint64_t tag) {
  return push({std::move(job), tag, true}, client);
}

bool WorkerPool::submit(std::function<void()> job, const std::string& client,
                        std::uint64_t tag) {
  return push({std::move(job), tag, false}, client);
}

std::size_t WorkerPool::cancel(std::uint64_t tag) {
  std::lock_guard lock(mutex_);
  std::size_t dropped = 0;
  for (auto it = queues_.begin(); it != queues_.end();) {
    auto& q = it->second;
    const auto kept = std::remove_if(q.begin(), q.end(), [&](const Job& j) {
      if (j.tag != tag) return false;
      bounded_ -= j.bounded;
      ++dropped;
      return true;
    });
    q.erase(kept, q.end());
    if (q.empty()) {
      turn_.erase(std::find(turn_.begin(), turn_.end(), it->first));
      it = queues_.erase(it);
    } else {
      ++it;
    }
  }
  queued_ -= dropped;
  return dropped;
}

std::size_t WorkerPool::queued() const {
  std::lock_guard lock(mutex_);
  return queued_;
}

void WorkerPool::shutdown() {
  {
    std::lock_guard lock(mutex_);
    if (stop_ && threads_.empty()) return;
    stop_ = true;
    queues_.clear();
    turn_.clear();
    queued_ = bounded_ = 0;
  }
  wake_.notify_all();
  for (auto& t : threads_)
    if (t.joinable()) t.join();
  threads_.clear();
}

void WorkerPool::loop() {
  for (;;) {
    Job job;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return stop_ || queued_ > 0; });
      if (stop_ && queued_ == 0) return;
      // The next client's oldest job; the client goes to the back of the line.
      const std::string client = std::move(turn_.front());
      turn_.pop_front();
      auto it = queues_.find(client);
      job = std::move(it->second.front());
      it->second.pop_front();
      if (it->second.empty())
        queues_.erase(it);
      else
        turn_.push_back(client);
      --queued_;
      bounded_ -= job.bounded;
      ++busy_;
    }
    job.run();
    --busy_;
  }
}

}  // namespace terralux::service
