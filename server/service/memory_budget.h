// The memory that calls in progress may hold together, shared by every client: replies being
// built or waiting for a slow reader, and the scratch of work on the workers. A call reserves
// its bound, known from the request, before any work, and keeps it until gRPC is done with
// it; a call whose bound does not fit is refused (RESOURCE_EXHAUSTED naming the budget), so
// that no mix of clients can take the server past it. The caches have budgets of their own.
#pragma once

#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

namespace terralux::service {

class MemoryBudget {
 public:
  explicit MemoryBudget(std::size_t bytes);
  ~MemoryBudget();
  MemoryBudget(const MemoryBudget&) = delete;
  MemoryBudget& operator=(const MemoryBudget&) = delete;

  // Bytes held from reserve() until it is destroyed (or moved from).
  class Reservation {
   public:
    Reservation() = default;
    Reservation(Reservation&& o) noexcept : budget_(o.budget_), bytes_(o.bytes_) {
      o.budget_ = nullptr;
    }
    Reservation& operator=(Reservation&& o) noexcept;
    ~Reservation();
    std::size_t bytes() const { return budget_ ? bytes_ : 0; }

   private:
    friend class MemoryBudget;
    Reservation(MemoryBudget* budget, std::size_t bytes) : budget_(budget), bytes_(bytes) {}
    MemoryBudget* budget_ = nullptr;
    std::size_t bytes_ = 0;
  };

  // `bytes` held for the caller, or nothing when they would take the total past the limit.
  std::optional<Reservation> reserve(std::size_t bytes);
  // What a refusal says: the bytes asked for, what is held, the limit and the option.
  std::string refusal(std::size_t bytes) const;

  std::size_t limit() const { return limit_; }
  std::size_t used() const;
  std::size_t peak() const;  // the most held at once
  long refused() const;

 private:
  void release(std::size_t bytes);
  static constexpr std::size_t kTrimAfter = std::size_t{64} << 20;
  const std::size_t limit_;
  mutable std::mutex mutex_;
  std::size_t used_ = 0, peak_ = 0;  // guarded by mutex_
  std::size_t highSinceTrim_ = 0;    // guarded by mutex_: the most held since malloc_trim
  // malloc_trim runs here, not on the gRPC thread whose call ended (it walks every arena).
  void trimmer();
  std::condition_variable trimWanted_;
  bool trim_ = false, stopping_ = false;  // guarded by mutex_
  long refused_ = 0;                 // guarded by mutex_
  std::thread trimmer_;  // last: it starts once every member above is made
};

}  // namespace terralux::service
