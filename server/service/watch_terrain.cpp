// WatchTerrain: a reactor subscribed to the change feed.
#include <deque>

#include "service/rpc_status.h"
#include "service/stream_reactor.h"
#include "service/tile_service.h"

namespace terralux::service {

// One WatchTerrain call: subscribed to the feed, it writes each change as it comes (the
// backlog first), one write at a time, and ends on cancel or when the feed closes.
class TileService::TerrainWatch final : public StreamReactor<v1::TerrainChange> {
 public:
  TerrainWatch(TileService& service, grpc::CallbackServerContext* context, std::uint64_t id,
               Clock::time_point t0, const std::string& terrain, std::uint64_t since)
      : StreamReactor(*context), service_(service), id_(id), t0_(t0), terrain_(terrain) {
    grpc::Status s = service_.openStream(*context, slot_);
    std::optional<ChangeFeed::Subscription> sub;
    if (s.ok())
      sub = service_.changes_.subscribe(
          terrain, since, [this](const std::optional<v1::TerrainChange>& c) { heard(c); });
    if (s.ok() && !sub) s = kShuttingDown;
    std::unique_lock lock(mutex_);
    if (!s.ok()) end(s);
    if (sub) {
      subscription_ = sub->id;
      if (sub->gap) {
        // Older changes are gone: one message for all of them, then carry on from the newest.
        v1::TerrainChange all = sub->backlog.back();
        all.clear_invalidated();
        all.set_all_tiles(true);
        sub->backlog = {all};
      }
      // Changes heard since subscribing are newer than the backlog: it goes first.
      pending_.insert(pending_.begin(), sub->backlog.begin(), sub->backlog.end());
    }
    ready_ = true;
    step(lock);
  }
  void OnDone() override {
    if (subscription_) service_.changes_.unsubscribe(*subscription_);
    delete this;
  }

 private:
  // From the feed, under its lock: a new change, or nullopt when the server shuts down.
  void heard(const std::optional<v1::TerrainChange>& change) {
    std::unique_lock lock(mutex_);
    if (change)
      pending_.push_back(*change);
    else
      end(kShuttingDown);
    step(lock);
  }
  // Writes the next change, or finishes.
  void step(std::unique_lock<std::mutex>& lock) override {
    if (!ready_ || finished_ || writing_) return;
    if (!ending_) {
      if (pending_.empty()) return;
      write(std::move(pending_.front()));
      pending_.pop_front();
      return;
    }
    finish(lock, service_.log_, {"WatchTerrain", terrain_, 0, {}, since(t0_), id_, ""});
  }

  TileService& service_;
  const std::uint64_t id_;
  const Clock::time_point t0_;
  const std::string terrain_;
  std::optional<Slot> slot_;
  std::optional<std::uint64_t> subscription_;  // set in the constructor only
  std::deque<v1::TerrainChange> pending_;  // guarded by mutex_
  bool ready_ = false;  // guarded by mutex_: the backlog is in pending_
};

grpc::ServerWriteReactor<v1::TerrainChange>* TileService::WatchTerrain(
    grpc::CallbackServerContext* context, const v1::WatchTerrainRequest* request) {
  const std::uint64_t requestId = log_.nextId();
  const auto t0 = Clock::now();
  const ServedTerrain* terrain = terrains_.find(request->terrain());
  grpc::Status s = grpc::Status::OK;
  if (!terrain) s = unknownTerrain(terrains_, request->terrain());
  if (s.ok() && request->since_version() > terrain->version())
    s = invalid("since_version " + std::to_string(request->since_version()) +
                " is ahead of the terrain's version " + std::to_string(terrain->version()));
  if (!s.ok()) {
    log_.write({"WatchTerrain", request->terrain(), 0, s, since(t0), requestId, ""});
    return new Refused<v1::TerrainChange>(s);
  }
  const std::uint64_t since =
      request->since_version() != 0 ? request->since_version() : terrain->version();
  return new TerrainWatch(*this, context, requestId, t0, terrain->name(), since);
}

}  // namespace terralux::service
