// The recent changes of each terrain, for WatchTerrain: published by edits, pushed to the
// watchers that subscribed. A bounded history per terrain lets a watcher that reconnects
// catch up; one that fell further behind is told that every tile may have changed.
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

class ChangeFeed {
 public:
  // Called with each new change of the terrain, or with nullopt once when the feed closes.
  // It runs under the feed's lock: it must not call back into the feed.
  using Listener = std::function<void(const std::optional<v1::TerrainChange>&)>;

  explicit ChangeFeed(std::size_t history = 64) : history_(history) {}

  void publish(const v1::TerrainChange& change);

  // The changes of `terrain` after `version`, oldest first; `*gap` is set when some of them
  // are no longer held.
  std::vector<v1::TerrainChange> after(const std::string& terrain, std::uint64_t version,
                                       bool* gap);

  // Registers `listener` for the changes of `terrain` after the ones returned, which are
  // after(terrain, version, gap) taken at the same instant, so that none is missed or seen
  // twice. The id is for unsubscribe; nullopt when the feed is closed.
  struct Subscription {
    std::uint64_t id = 0;
    std::vector<v1::TerrainChange> backlog;
    bool gap = false;
  };
  std::optional<Subscription> subscribe(const std::string& terrain, std::uint64_t version,
                                        Listener listener);
  // After it returns, the listener is not running and will not be called again.
  void unsubscribe(std::uint64_t id);
  // Tells every listener that the feed ends (shutdown); later subscriptions are refused.
  void close();

 private:
  std::vector<v1::TerrainChange> afterLocked(const std::string& terrain, std::uint64_t version,
                                             bool* gap) const;
  std::size_t history_;
  std::mutex mutex_;
  std::map<std::string, std::deque<v1::TerrainChange>> changes_;  // guarded by mutex_
  struct Watcher {
    std::string terrain;
    Listener listener;
  };
  std::map<std::uint64_t, Watcher> watchers_;  // guarded by mutex_
  std::uint64_t nextId_ = 1;                   // guarded by mutex_
  bool closed_ = false;                        // guarded by mutex_
};

}  // namespace terralux::service
