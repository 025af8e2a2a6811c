// The streams of tiles made on the workers: StreamLightmaps (a request planned into tiles
// and sun positions) and StreamHorizonTiles (a list of tiles), through one reactor that keeps
// a window of them on the workers and writes each as it finishes.
#include <cmath>
#include <deque>
#include <functional>
#include <set>
#include <tuple>

#include "geo/sun_position.h"
#include "service/call_bounds.h"
#include "service/horizon_tile.h"
#include "service/rpc_status.h"
#include "service/stream_reactor.h"
#include "service/tile_compute.h"
#include "service/tile_service.h"

namespace terralux::service {

namespace {

// The tiles of a StreamLightmaps request in the order they are computed (steps, rows,
// columns), or the status that refuses it.
grpc::Status planStream(const TerrainRegistry& terrains, const ServiceLimits& limits,
                        const v1::StreamLightmapsRequest& request, const ServedTerrain*& terrain,
                        TileRequest& tileRequest, std::vector<TileJob>& jobs) {
  v1::TileId first;
  first.set_level(request.level());
  first.set_x(request.x0());
  first.set_y(request.y0());
  grpc::Status s = checkTile(terrains, request.terrain(), first, &terrain);
  if (!s.ok()) return s;
  v1::TileId last = first;
  last.set_x(request.x1());
  last.set_y(request.y1());
  s = checkTile(terrains, request.terrain(), last, &terrain);
  if (!s.ok()) return s;
  if (request.x1() < request.x0() || request.y1() < request.y0())
    return invalid("empty region: x1 < x0 or y1 < y0");
  try {
    tileRequest = tileRequestFrom(request.lighting(), terrain);
  } catch (const InvalidInput& e) {
    return invalid(e.what());
  }
  if (s = checkVoidFill(*terrain, tileRequest.void_fill); !s.ok()) return s;
  const LightingParams& params = tileRequest.lighting;
  if (request.steps() < 0) return invalid("steps must be >= 0");
  if (request.steps() > 0 && request.lighting().time().empty() &&
      !std::isfinite(request.azimuth_end_deg()))
    return invalid("azimuth_end_deg must be finite");
  if (!request.time_end().empty() && request.lighting().time().empty())
    return invalid("time_end needs lighting.time");
  if (request.steps() > limits.max_steps)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "steps " + std::to_string(request.steps()) + " over the limit of " +
                std::to_string(limits.max_steps)};
  const long tiles = static_cast<long>(request.x1() - request.x0() + 1) *
                     (request.y1() - request.y0() + 1) * (request.steps() + 1);
  if (tiles > limits.max_stream_tiles)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            std::to_string(tiles) + " tiles (region x steps) over the limit of " +
                std::to_string(limits.max_stream_tiles)};
  const std::string& t0text = request.lighting().time();
  geo::UtcTime timeFrom{}, timeTo{};
  try {
    if (!t0text.empty()) {
      timeFrom = parseRequestTime("lighting.time", t0text);
      timeTo = request.time_end().empty() ? timeFrom
                                           : parseRequestTime("time_end", request.time_end());
    }
  } catch (const InvalidInput& e) {
    return invalid(e.what());
  }
  if (timeTo.unix_seconds < timeFrom.unix_seconds)
    return invalid("time_end is before lighting.time");
  const double a0 = degrees(params.sun_azimuth);
  for (int step = 0; step <= request.steps(); ++step) {
    const double f = request.steps() == 0 ? 0.0 : static_cast<double>(step) / request.steps();
    double az = a0 + (request.azimuth_end_deg() - a0) * f, el = degrees(params.sun_elevation);
    std::string when;
    if (!t0text.empty()) {
      const geo::UtcTime t{timeFrom.unix_seconds + f * (timeTo.unix_seconds - timeFrom.unix_seconds)};
      when = geo::formatIso8601(t);
      try {
        const SunDirectionDeg sun = sunFor(terrain, request.lighting(), when);
        az = sun.azimuth;
        el = sun.elevation;
      } catch (const InvalidInput& e) {
        return invalid(e.what());
      }
    } else if (request.steps() == 0) {
      az = a0;
    }
    for (int y = request.y0(); y <= request.y1(); ++y)
      for (int x = request.x0(); x <= request.x1(); ++x) {
        jobs.push_back(jobFor(*terrain, {request.level(), x, y}, step, az, el, when));
      }
  }
  return grpc::Status::OK;
}

}  // namespace

// One stream of `count` tiles, tile i made by make(i, reply) on a worker. It keeps up to
// `window_` of its tiles queued, running or waiting to be written; each finished tile starts a
// write if none is in flight, each finished write starts the next and queues more. It ends
// when every tile is written, on cancel (its queued jobs are taken out at once), on a failed
// tile, or after the shutdown grace.
template <class Reply>
class TileService::TileStream final : public StreamReactor<Reply>, public OpenStream {
 public:
  using Make = std::function<void(std::size_t i, Reply& reply)>;
  using Base = StreamReactor<Reply>;
  using Base::end, Base::write, Base::finish, Base::mutex_, Base::ending_, Base::writing_,
      Base::finished_, Base::written_;
  // replyBytes: the most one of its replies takes (call_bounds.h), for the memory budget.
  TileStream(TileService& service, grpc::CallbackServerContext* context, std::uint64_t id,
             Clock::time_point t0, const char* rpc, const std::string& terrainName,
             std::size_t count, std::size_t replyBytes, Make make)
      : Base(*context), service_(service), id_(id), t0_(t0), rpc_(rpc), terrainName_(terrainName),
        client_(clientOf(*context)), connection_(context->peer()), count_(count), make_(std::move(make)),
        window_(streamWindow(replyBytes, service.memory_.limit(),
                             2 * static_cast<std::size_t>(std::max(1, service.workers_.workers())))) {
    grpc::Status s = service_.openStream(*context, slot_);
    if (s.ok()) s = service_.reserve(streamBytes(replyBytes, window_), held_);
    {
      std::lock_guard lock(service_.streamsMutex_);
      service_.open_.insert(this);
    }
    std::unique_lock lock(mutex_);
    if (!s.ok()) end(s);
    step(lock);
  }
  void OnDone() override {
    {
      std::lock_guard lock(service_.streamsMutex_);
      service_.open_.erase(this);
    }
    delete this;
  }
  // Looks at the shutdown time now rather than at the next event.
  void poke() override {
    std::unique_lock lock(mutex_);
    step(lock);
  }

 private:
  void run(std::size_t i) {
    {
      std::unique_lock lock(mutex_);
      if (ending_) {
        --outstanding_;
        ++service_.dropped_;
        return step(lock);
      }
    }
    Reply tile;
    grpc::Status failed;
    std::string detail;
    try {
      make_(i, tile);
      ++service_.computed_;
    } catch (const std::exception& e) {
      failed = failedTile(e, id_, detail);
    }
    std::unique_lock lock(mutex_);
    --outstanding_;
    if (ending_) ++service_.abandoned_;
    if (!failed.ok() && !ending_) {
      detail_ = detail;
      end(failed);
    } else if (!ending_) {
      done_.push_back(std::move(tile));
    }
    step(lock);
  }
  // Queues, writes or finishes.
  void step(std::unique_lock<std::mutex>& lock) override {
    if (!ending_ && service_.shuttingDown_ &&
        Clock::now().time_since_epoch().count() >= service_.shutdownAt_.load())
      end({grpc::StatusCode::UNAVAILABLE,
           "the server is shutting down; " + std::to_string(written_) + " of " +
               std::to_string(count_) + " tiles were sent"});
    while (!ending_ && next_ < count_ && outstanding_ + done_.size() < window_) {
      if (!service_.workers_.submit([this, i = next_] { run(i); }, client_, id_, connection_)) {
        end(kShuttingDown);
        break;
      }
      ++outstanding_;
      ++next_;
    }
    if (!ending_ && !writing_ && !done_.empty()) {
      Reply tile = std::move(done_.front());
      done_.pop_front();
      if (const grpc::Status s = checkSize(tile, service_.limits_.max_message_bytes); s.ok())
        write(std::move(tile));
      else
        end(s);
    }
    if (ending_ && !unqueued_) {
      // Nothing more is queued once ending: take out what is, so the workers are free now.
      const std::size_t n = service_.workers_.cancel(id_);
      outstanding_ -= static_cast<int>(n);
      service_.dropped_ += static_cast<long>(n);
      unqueued_ = true;
    }
    const bool allWritten = next_ == count_ && done_.empty();
    if (finished_ || writing_ || outstanding_ > 0 || (!ending_ && !allWritten)) return;
    finish(lock, service_.log_, {rpc_, terrainName_, 0, {}, since(t0_), id_, detail_});
  }

  TileService& service_;
  const std::uint64_t id_;
  const Clock::time_point t0_;
  const char* rpc_;
  const std::string terrainName_, client_, connection_;  // connection_: the worker pool's flow
  const std::size_t count_;
  const Make make_;
  const std::size_t window_;
  std::optional<Slot> slot_;
  std::optional<MemoryBudget::Reservation> held_;  // until OnDone
  std::size_t next_ = 0;               // guarded by mutex_: the next job to queue
  int outstanding_ = 0;                // guarded by mutex_: jobs queued or running
  std::deque<Reply> done_;             // guarded by mutex_: finished, not yet written
  bool unqueued_ = false;              // guarded by mutex_: its queued jobs taken out
  std::string detail_;                 // guarded by mutex_: a failed tile's detail, for the log
};

grpc::ServerWriteReactor<v1::LightmapTile>* TileService::StreamLightmaps(
    grpc::CallbackServerContext* context, const v1::StreamLightmapsRequest* request) {
  const std::uint64_t requestId = log_.nextId();
  const auto t0 = Clock::now();
  std::vector<TileJob> jobs;
  TileRequest tileRequest;
  const ServedTerrain* terrain = nullptr;
  grpc::Status status = planStream(terrains_, limits_, *request, terrain, tileRequest, jobs);
  if (status.ok() && shuttingDown_) status = kShuttingDown;
  if (!status.ok()) {
    log_.write({"StreamLightmaps", request->terrain(), 0, status, since(t0), requestId, ""});
    return new Refused<v1::LightmapTile>(status);
  }
  const std::size_t reply = lightmapReplyBytes(largestTileSamples(*terrain), tileRequest.encoding,
                                               tileRequest.void_fill.has_value());
  if (tileRequest.encoding != TileEncoding::kExr)
    if (const grpc::Status s = checkSize(reply, limits_.max_message_bytes); !s.ok()) {
      log_.write({"StreamLightmaps", request->terrain(), 0, s, since(t0), requestId, ""});
      return new Refused<v1::LightmapTile>(s);
    }
  auto shared = std::make_shared<const std::pair<TileRequest, std::vector<TileJob>>>(
      std::move(tileRequest), std::move(jobs));
  const std::size_t count = shared->second.size();
  return new TileStream<v1::LightmapTile>(
      *this, context, requestId, t0, "StreamLightmaps", request->terrain(), count, reply,
      [this, terrain, shared](std::size_t i, v1::LightmapTile& tile) {
        const TileJob& job = shared->second[i];
        computeTile(*lit(*terrain, shared->first.void_fill), cache_, shared->first, job,
                    limits_.replica, tile);
        if (shared->first.void_fill)
          tile.set_void_mask(voidMask(*terrain, job.tile.level,
                                      terrain->tileWindow(job.tile.level, job.tile.x, job.tile.y)));
      });
}

grpc::ServerWriteReactor<v1::HorizonTile>* TileService::StreamHorizonTiles(
    grpc::CallbackServerContext* context, const v1::StreamHorizonTilesRequest* request) {
  const std::uint64_t requestId = log_.nextId();
  const auto t0 = Clock::now();
  const ServedTerrain* terrain = nullptr;
  grpc::Status status;
  if (request->tiles_size() == 0) status = invalid("tiles is empty");
  if (status.ok() && request->tiles_size() > limits_.max_stream_tiles)
    status = {grpc::StatusCode::RESOURCE_EXHAUSTED,
              std::to_string(request->tiles_size()) + " tiles over the limit of " +
                  std::to_string(limits_.max_stream_tiles)};
  std::set<std::tuple<int, int, int>> seen;
  for (int i = 0; status.ok() && i < request->tiles_size(); ++i) {
    const v1::TileId& t = request->tiles(i);
    status = checkTile(terrains_, request->terrain(), t, &terrain);
    if (status.ok() && !seen.insert({t.level(), t.x(), t.y()}).second)
      status = invalid("tile (" + std::to_string(t.x()) + ", " + std::to_string(t.y()) +
                       ") of level " + std::to_string(t.level()) + " is asked for twice");
  }
  std::optional<geo::VoidFill> fill;
  if (status.ok()) status = voidFillOf(*terrain, "void_fill", request->void_fill(), fill);
  if (status.ok() && shuttingDown_) status = kShuttingDown;
  std::size_t reply = 0;
  if (status.ok()) {
    reply = horizonReplyBytes(largestTileSamples(*terrain), terrain->directions(),
                              request->half_float(), request->with_elevation());
    status = checkSize(reply, limits_.max_message_bytes);
  }
  if (!status.ok()) {
    log_.write({"StreamHorizonTiles", request->terrain(), 0, status, since(t0), requestId, ""});
    return new Refused<v1::HorizonTile>(status);
  }
  auto asked = std::make_shared<const v1::StreamHorizonTilesRequest>(*request);
  return new TileStream<v1::HorizonTile>(
      *this, context, requestId, t0, "StreamHorizonTiles", request->terrain(),
      static_cast<std::size_t>(request->tiles_size()), reply,
      [this, terrain, asked, fill](std::size_t i, v1::HorizonTile& tile) {
        v1::GetHorizonTileRequest one;
        one.set_terrain(asked->terrain());
        *one.mutable_tile() = asked->tiles(static_cast<int>(i));
        one.set_half_float(asked->half_float());
        const auto source = lit(*terrain, fill);
        if (!asked->with_elevation()) return fillHorizonTile(cache_, *source, one, &tile);
        fillHorizonTileWithElevation(cache_, *source, one, &tile);
        if (fill) {
          const v1::TileId& t = one.tile();
          tile.mutable_elevation()->set_void_mask(
              voidMask(*terrain, t.level(), terrain->tileWindow(t.level(), t.x(), t.y())));
        }
      });
}

void TileService::beginShutdown(std::chrono::milliseconds grace) {
  shutdownAt_ = (Clock::now() + grace).time_since_epoch().count();
  shuttingDown_ = true;
  changes_.close();
  // Streams check the time at each finished tile and write; without grace, end them now.
  if (grace.count() <= 0) {
    std::lock_guard lock(streamsMutex_);
    for (OpenStream* s : open_) s->poke();
  }
}

}  // namespace terralux::service
