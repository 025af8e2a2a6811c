// A cache of values that are costly to make, kept within a byte budget (least recently used
// out first), each made once however many ask for it at the same time (single flight): the
// first caller of claim() makes it, the others wait on its future. It knows nothing of what
// it holds; the geometry cache and its tests are its users.
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <future>
#include <list>
#include <map>
#include <mutex>
#include <optional>

namespace terralux::service {

template <class Key, class Value>
class ByteBudgetCache {
 public:
  explicit ByteBudgetCache(std::size_t budgetBytes) : budget_(budgetBytes) {}

  // What claim() gives: the entry's future and, for the one caller that must make the value,
  // the promise it keeps, then publish() (a value) or abandon() (an exception). The ticket
  // names this making of the entry: if the entry is dropped or replaced meanwhile, publishing
  // it is a no-op.
  struct Claim {
    std::shared_future<Value> future;
    std::optional<std::promise<Value>> promise;  // set: this caller makes the value
    std::uint64_t ticket = 0;
  };
  Claim claim(const Key& key) {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it != entries_.end()) {
      lru_.splice(lru_.begin(), lru_, it->second.lru);
      return {it->second.future, std::nullopt, 0};
    }
    Claim c;
    c.promise.emplace();
    c.future = c.promise->get_future().share();
    c.ticket = ++tickets_;
    lru_.push_front(key);
    entries_.emplace(key, Entry{c.future, 0, false, c.ticket, lru_.begin()});
    ++claims_;
    return c;
  }
  // After the claim's promise got its value: counts `bytes` against the budget, then evicts.
  void publish(const Key& key, std::uint64_t ticket, std::size_t bytes) {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end() || it->second.ticket != ticket) return;
    it->second.bytes = bytes;
    it->second.finished = true;
    bytes_ += bytes;
    evict();
  }
  // After the claim's promise got an exception: the entry goes, so the next claim makes it.
  void abandon(const Key& key, std::uint64_t ticket) {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end() || it->second.ticket != ticket) return;
    erase(it);
  }
  // The value of `key` if it is cached and made (not one still being made, nor a failure).
  std::optional<Value> ready(const Key& key) const {
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end() || !it->second.finished ||
        it->second.future.wait_for(std::chrono::seconds(0)) != std::future_status::ready)
      return std::nullopt;
    return it->second.future.get();
  }
  // Puts a made value in `key`'s place (an entry being made is superseded), then evicts.
  void put(const Key& key, Value value, std::size_t bytes) {
    std::promise<Value> made;
    made.set_value(std::move(value));
    std::lock_guard lock(mutex_);
    auto it = entries_.find(key);
    if (it == entries_.end()) {
      lru_.push_front(key);
      it = entries_.emplace(key, Entry{}).first;
      it->second.lru = lru_.begin();
    }
    bytes_ += bytes;
    bytes_ -= it->second.bytes;
    it->second = Entry{made.get_future().share(), bytes, true, ++tickets_, it->second.lru};
    evict();
  }
  // Drops the entries for which drop(key, made) is true; returns how many. Callers of one
  // dropped while being made still get its value; the cache keeps no copy.
  template <class Drop>
  int dropIf(Drop drop) {
    std::lock_guard lock(mutex_);
    int dropped = 0;
    for (auto it = entries_.begin(); it != entries_.end();) {
      if (drop(it->first, it->second.finished)) {
        it = erase(it);
        ++dropped;
      } else {
        ++it;
      }
    }
    return dropped;
  }
  std::size_t bytes() const {
    std::lock_guard lock(mutex_);
    return bytes_;
  }
  std::size_t budget() const { return budget_; }
  // Entries claimed to be made (not counting put()).
  int claims() const {
    std::lock_guard lock(mutex_);
    return claims_;
  }

 private:
  struct Entry {
    std::shared_future<Value> future;
    std::size_t bytes = 0;
    bool finished = false;
    std::uint64_t ticket = 0;
    typename std::list<Key>::iterator lru;
  };
  using Iterator = typename std::map<Key, Entry>::iterator;
  Iterator erase(Iterator it) {  // requires mutex_
    bytes_ -= it->second.bytes;
    lru_.erase(it->second.lru);
    return entries_.erase(it);
  }
  // Drops least recently used, made entries until within budget. The most recent stays even
  // if it alone is over the budget (its callers hold their own references anyway), and an
  // entry being made stops the eviction: it is not counted yet.
  void evict() {  // requires mutex_
    while (bytes_ > budget_ && lru_.size() > 1) {
      auto it = entries_.find(lru_.back());
      if (!it->second.finished) break;
      erase(it);
    }
  }

  const std::size_t budget_;
  mutable std::mutex mutex_;
  std::map<Key, Entry> entries_;  // guarded by mutex_
  std::list<Key> lru_;            // guarded by mutex_; front = most recent
  std::size_t bytes_ = 0;         // guarded by mutex_
  int claims_ = 0;                // guarded by mutex_
  std::uint64_t tickets_ = 0;     // guarded by mutex_
};

}  // namespace terralux::service
