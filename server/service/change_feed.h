// The recent changes of each terrain, for WatchTerrain: published by edits, waited on by
// watchers. A bounded history per terrain lets a watcher that reconnects catch up; one that
// fell further behind is told that every tile may have changed.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <map>
#include <mutex>
#include <string>
#include <vector>

#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

class ChangeFeed {
 public:
  explicit ChangeFeed(std::size_t history = 64) : history_(history) {}

  void publish(const v1::TerrainChange& change);

  // The changes of `terrain` after `version`, oldest first, waiting up to `wait` for one when
  // there is none yet. `*gap` is set when some of them are no longer held.
  std::vector<v1::TerrainChange> after(const std::string& terrain, std::uint64_t version,
                                       std::chrono::milliseconds wait, bool* gap);

 private:
  std::size_t history_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::map<std::string, std::deque<v1::TerrainChange>> changes_;  // guarded by mutex_
};

}  // namespace terralux::service
