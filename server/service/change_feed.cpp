#include "service/change_feed.h"

namespace terralux::service {

void ChangeFeed::publish(const v1::TerrainChange& change) {
  {
    std::lock_guard lock(mutex_);
    auto& q = changes_[change.terrain()];
    q.push_back(change);
    while (q.size() > history_) q.pop_front();
  }
  changed_.notify_all();
}

std::vector<v1::TerrainChange> ChangeFeed::after(const std::string& terrain,
                                                 std::uint64_t version,
                                                 std::chrono::milliseconds wait, bool* gap) {
  std::unique_lock lock(mutex_);
  auto newer = [&] {
    const auto it = changes_.find(terrain);
    return it != changes_.end() && !it->second.empty() && it->second.back().version() > version;
  };
  changed_.wait_for(lock, wait, newer);
  std::vector<v1::TerrainChange> out;
  *gap = false;
  const auto it = changes_.find(terrain);
  if (it == changes_.end()) return out;
  for (const auto& c : it->second)
    if (c.version() > version) out.push_back(c);
  // Versions go up by one per change: a first one beyond version + 1 means some were dropped.
  if (!out.empty() && out.front().version() > version + 1) *gap = true;
  return out;
}

}  // namespace terralux::service
