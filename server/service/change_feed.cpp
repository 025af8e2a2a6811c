#include "service/change_feed.h"

namespace terralux::service {

void ChangeFeed::publish(const v1::TerrainChange& change) {
  std::lock_guard lock(mutex_);
  auto& q = changes_[change.terrain()];
  q.push_back(change);
  while (q.size() > history_) q.pop_front();
  const std::optional<v1::TerrainChange> c = change;
  for (auto& [id, w] : watchers_)
    if (w.terrain == change.terrain()) w.listener(c);
}

std::vector<v1::TerrainChange> ChangeFeed::afterLocked(const std::string& terrain,
                                                       std::uint64_t version, bool* gap) const {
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

std::vector<v1::TerrainChange> ChangeFeed::after(const std::string& terrain,
                                                 std::uint64_t version, bool* gap) {
  std::lock_guard lock(mutex_);
  return afterLocked(terrain, version, gap);
}

std::optional<ChangeFeed::Subscription> ChangeFeed::subscribe(const std::string& terrain,
                                                              std::uint64_t version,
                                                              Listener listener) {
  std::lock_guard lock(mutex_);
  if (closed_) return std::nullopt;
  Subscription s;
  s.id = nextId_++;
  s.backlog = afterLocked(terrain, version, &s.gap);
  watchers_[s.id] = {terrain, std::move(listener)};
  return s;
}

void ChangeFeed::unsubscribe(std::uint64_t id) {
  std::lock_guard lock(mutex_);
  watchers_.erase(id);
}

void ChangeFeed::close() {
  std::lock_guard lock(mutex_);
  if (closed_) return;
  closed_ = true;
  for (auto& [id, w] : watchers_) w.listener(std::nullopt);
}

}  // namespace terralux::service
