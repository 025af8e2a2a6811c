#include "service/worker_pool.h"

#include <algorithm>
#include <cstdio>
#include <exception>

namespace terralux::service {

WorkerPool::WorkerPool(int workers, std::size_t maxQueue) : maxQueue_(maxQueue) {
  if (workers < 1) workers = std::max(1u, std::thread::hardware_concurrency());
  for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { loop(); });
}

WorkerPool::~WorkerPool() { shutdown(); }

bool WorkerPool::push(Job job, const std::string& client, const std::string& flow) {
  {
    std::lock_guard lock(mutex_);
    if (stop_ || (job.bounded && bounded_ >= maxQueue_)) return false;
    auto [c, newClient] = queues_.try_emplace(client);
    if (newClient) turn_.push_back(client);
    auto& q = c->second.flows[flow];
    if (q.empty()) c->second.turn.push_back(flow);
    bounded_ += job.bounded;
    ++queued_;
    q.push_back(std::move(job));
  }
  wake_.notify_one();
  return true;
}

bool WorkerPool::trySubmit(std::function<void()> job, const std::string& client,
                           std::uint64_t tag, const std::string& flow) {
  return push({std::move(job), tag, true}, client, flow);
}

bool WorkerPool::submit(std::function<void()> job, const std::string& client,
                        std::uint64_t tag, const std::string& flow) {
  return push({std::move(job), tag, false}, client, flow);
}

std::size_t WorkerPool::cancel(std::uint64_t tag) {
  std::lock_guard lock(mutex_);
  std::size_t dropped = 0;
  for (auto it = queues_.begin(); it != queues_.end();) {
    Client& c = it->second;
    for (auto f = c.flows.begin(); f != c.flows.end();) {
      auto& q = f->second;
      const auto kept = std::remove_if(q.begin(), q.end(), [&](const Job& j) {
        if (j.tag != tag) return false;
        bounded_ -= j.bounded;
        ++dropped;
        return true;
      });
      q.erase(kept, q.end());
      if (q.empty()) {
        c.turn.erase(std::find(c.turn.begin(), c.turn.end(), f->first));
        f = c.flows.erase(f);
      } else {
        ++f;
      }
    }
    if (c.flows.empty()) {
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
      // The next client's next flow's oldest job; the flow, and the client, go to the back
      // of their lines.
      std::string client = std::move(turn_.front());
      turn_.pop_front();
      auto it = queues_.find(client);
      Client& c = it->second;
      std::string flow = std::move(c.turn.front());
      c.turn.pop_front();
      auto f = c.flows.find(flow);
      job = std::move(f->second.front());
      f->second.pop_front();
      if (f->second.empty())
        c.flows.erase(f);
      else
        c.turn.push_back(std::move(flow));
      if (c.flows.empty())
        queues_.erase(it);
      else
        turn_.push_back(std::move(client));
      --queued_;
      bounded_ -= job.bounded;
      ++busy_;
    }
    // A job handles its own errors (a call's status); one that escapes is logged and the
    // worker goes on, rather than std::terminate taking the server down.
    try {
      job.run();
    } catch (const std::exception& e) {
      std::fprintf(stderr, "terralux-server: a worker's job failed: %s\n", e.what());
    } catch (...) {
      std::fprintf(stderr, "terralux-server: a worker's job failed\n");
    }
    --busy_;
  }
}

}  // namespace terralux::service
