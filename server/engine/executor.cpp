#include "engine/executor.h"

#include <algorithm>

namespace terralux {

ThreadPool::ThreadPool(int threads)
    : threads_(threads > 0 ? threads
                           : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))) {
  for (int i = 1; i < threads_; ++i) workers_.emplace_back([this] { workerLoop(); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& t : workers_) t.join();
}

void ThreadPool::runChunks() {
  std::unique_lock lock(mutex_);
  while (next_ < n_) {
    const std::size_t begin = next_;
    // Guided: a share of what is left, never under chunk_. Large chunks early keep the hand-outs
    // few; small ones at the end leave no thread long alone with the last of the work.
    const std::size_t share = (n_ - begin) / (static_cast<std::size_t>(threads_) * 4);
    const std::size_t end = std::min(n_, begin + std::max(chunk_, share));
    next_ = end;
    const auto* body = body_;
    lock.unlock();
    (*body)(begin, end);
    lock.lock();
  }
}

void ThreadPool::workerLoop() {
  unsigned seen = 0;
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    ++active_;
    lock.unlock();
    runChunks();
    lock.lock();
    if (--active_ == 0) done_.notify_all();
  }
}

void ThreadPool::parallelFor(std::size_t n,
                             const std::function<void(std::size_t, std::size_t)>& body) {
  if (n == 0) return;
  if (threads_ == 1 || n == 1) {
    body(0, n);
    return;
  }
  // One loop at a time: callers on other threads (the service's workers, each computing a
  // tile) take turns instead of overwriting each other's loop state.
  std::lock_guard turn(callMutex_);
  {
    std::lock_guard lock(mutex_);
    body_ = &body;
    n_ = n;
    next_ = 0;
    // The smallest chunk: a 32nd of a thread's share, so that uneven chunks balance out.
    chunk_ = std::max<std::size_t>(1, n / (static_cast<std::size_t>(threads_) * 32));
    ++generation_;
  }
  wake_.notify_all();
  runChunks();
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return active_ == 0 && next_ >= n_; });
  body_ = nullptr;
  n_ = 0;
}

}  // namespace terralux
