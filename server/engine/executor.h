// Parallel loops for the engine. The engine never owns threads of its own: callers pass an
// Executor (a thread pool here, the service's workers later), or a thread count.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace terralux {

// Runs body(begin, end) over [0, n) split into chunks, and returns when all are done.
class Executor {
 public:
  virtual ~Executor() = default;
  // Number of chunks worth creating for an even load (a small multiple of the threads).
  virtual int concurrency() const = 0;
  virtual void parallelFor(std::size_t n,
                           const std::function<void(std::size_t begin, std::size_t end)>& body) = 0;
};

// Runs everything on the calling thread; for tests and for callers that are already parallel.
class InlineExecutor final : public Executor {
 public:
  int concurrency() const override { return 1; }
  void parallelFor(std::size_t n,
                   const std::function<void(std::size_t, std::size_t)>& body) override {
    if (n > 0) body(0, n);
  }
};

// A fixed set of worker threads; the calling thread works too. Chunks are handed out
// dynamically, so uneven work (rays of different length) still balances. Safe to call from
// several threads at once (the loops run one after another); a body must not call
// parallelFor on the same pool.
class ThreadPool final : public Executor {
 public:
  // threads <= 0 means std::thread::hardware_concurrency().
  explicit ThreadPool(int threads = 0);
  ~ThreadPool() override;
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int concurrency() const override { return threads_; }
  void parallelFor(std::size_t n,
                   const std::function<void(std::size_t, std::size_t)>& body) override;

 private:
  void workerLoop();
  void runChunks();

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex callMutex_;  // held for a whole parallelFor
  std::mutex mutex_;
  std::condition_variable wake_;
  std::condition_variable done_;
  const std::function<void(std::size_t, std::size_t)>* body_ = nullptr;  // guarded by mutex_
  std::size_t n_ = 0, chunk_ = 1, next_ = 0;                               // guarded by mutex_
  int active_ = 0;                                                         // guarded by mutex_
  unsigned generation_ = 0;                                                // guarded by mutex_
  bool stop_ = false;                                                      // guarded by mutex_
};

}  // namespace terralux
