// A shared mutex under which a waiting writer gets in: readers pass a turnstile that the
// writer holds while it waits, so a steady stream of tile computations cannot keep an edit
// out indefinitely (glibc's rwlock, under std::shared_mutex, prefers readers). Usable with
// std::unique_lock and std::shared_lock. Not recursive: a reader must not lock it again.
#pragma once

#include <mutex>
#include <shared_mutex>

namespace terralux::service {

class WriterFirstMutex {
 public:
  void lock() {
    std::lock_guard turnstile(gate_);  // new readers wait here from now on
    rw_.lock();                        // until the readers inside have left
  }
  void unlock() { rw_.unlock(); }
  void lock_shared() {
    { std::lock_guard turnstile(gate_); }
    rw_.lock_shared();
  }
  void unlock_shared() { rw_.unlock_shared(); }

 private:
  std::mutex gate_;
  std::shared_mutex rw_;
};

}  // namespace terralux::service
