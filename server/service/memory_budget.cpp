#include "service/memory_budget.h"

#include <malloc.h>

#include <algorithm>

namespace terralux::service {

MemoryBudget::MemoryBudget(std::size_t bytes) : limit_(bytes), trimmer_([this] { trimmer(); }) {}

MemoryBudget::~MemoryBudget() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  trimWanted_.notify_all();
  trimmer_.join();
}

void MemoryBudget::trimmer() {
  std::unique_lock lock(mutex_);
  for (;;) {
    trimWanted_.wait(lock, [this] { return trim_ || stopping_; });
    if (stopping_) return;
    trim_ = false;
    lock.unlock();
    malloc_trim(0);
    lock.lock();
  }
}

MemoryBudget::Reservation& MemoryBudget::Reservation::operator=(Reservation&& o) noexcept {
  if (this != &o) {
    if (budget_) budget_->release(bytes_);
    budget_ = o.budget_;
    bytes_ = o.bytes_;
    o.budget_ = nullptr;
  }
  return *this;
}

MemoryBudget::Reservation::~Reservation() {
  if (budget_) budget_->release(bytes_);
}

std::optional<MemoryBudget::Reservation> MemoryBudget::reserve(std::size_t bytes) {
  std::lock_guard lock(mutex_);
  if (bytes > limit_ || used_ > limit_ - bytes) {
    ++refused_;
    return std::nullopt;
  }
  used_ += bytes;
  peak_ = std::max(peak_, used_);
  highSinceTrim_ = std::max(highSinceTrim_, used_);
  return Reservation(this, bytes);
}

void MemoryBudget::release(std::size_t bytes) {
  {
    std::lock_guard lock(mutex_);
    used_ -= bytes;
    // Nothing held any more after much was: what the replies took goes back to the system,
    // rather than staying in malloc's arenas (after a burst of streams, 1.3 GiB of them).
    if (used_ != 0 || highSinceTrim_ < kTrimAfter) return;
    highSinceTrim_ = 0;
    trim_ = true;
  }
  trimWanted_.notify_one();
}

std::string MemoryBudget::refusal(std::size_t bytes) const {
  const std::size_t mib = std::size_t{1} << 20;
  const std::string need = std::to_string((bytes + mib - 1) / mib) + " MiB";
  if (bytes > limit_)
    return "this call alone needs " + need + ", more than the server's whole memory for calls "
           "in progress, " + std::to_string(limit_ / mib) + " MiB (--memory-budget-mb): ask for "
           "smaller tiles or fewer directions";
  std::lock_guard lock(mutex_);
  return "the server's memory for calls in progress is taken: this call needs " + need + ", " +
         std::to_string(used_ / mib) + " of " + std::to_string(limit_ / mib) +
         " MiB are held (--memory-budget-mb); try again later";
}

std::size_t MemoryBudget::used() const {
  std::lock_guard lock(mutex_);
  return used_;
}

std::size_t MemoryBudget::peak() const {
  std::lock_guard lock(mutex_);
  return peak_;
}

long MemoryBudget::refused() const {
  std::lock_guard lock(mutex_);
  return refused_;
}

}  // namespace terralux::service
