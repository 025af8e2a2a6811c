#include "service/tile_service.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <span>
#include <stdexcept>
#include <cstdio>
#include <deque>
#include <memory>
#include <mutex>

#include "engine/window_lighting.h"
#include "geo/sun_position.h"
#include "service/sky_table.h"
#include "service/terrain_edits.h"
#include "service/tile_compute.h"
#include "service/tile_encoding.h"

namespace terralux::service {

namespace {

using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

grpc::Status invalid(const std::string& msg) {
  return {grpc::StatusCode::INVALID_ARGUMENT, msg};
}

grpc::Status unknownTerrain(const std::string& name) {
  return {grpc::StatusCode::NOT_FOUND, "unknown terrain '" + shownName(name) + "'"};
}

// A tile that could not be made: DATA_LOSS when the terrain's raster cannot be read there (a
// damaged file), INTERNAL otherwise. The client's message names the request; what went wrong
// (paths, library messages) goes to the log only, as `detail`. The server goes on serving.
grpc::Status failedTile(const std::exception& e, std::uint64_t id, std::string& detail) {
  detail = e.what();
  const std::string ref = " (request " + std::to_string(id) + "; the server's log has the details)";
  if (dynamic_cast<const geo::RasterError*>(&e))
    return {grpc::StatusCode::DATA_LOSS, "the terrain's raster could not be read here" + ref};
  if (dynamic_cast<const NonFiniteResult*>(&e))
    return {grpc::StatusCode::INTERNAL, std::string(e.what()) + ref};
  return {grpc::StatusCode::INTERNAL, "the tile could not be computed" + ref};
}

// RESOURCE_EXHAUSTED when a reply would not fit in one message: said to the client and logged
// as what it is, rather than failing inside gRPC after the handler returned OK.
grpc::Status checkSize(const google::protobuf::Message& reply, std::size_t limit) {
  const std::size_t bytes = reply.ByteSizeLong();
  if (bytes <= limit) return grpc::Status::OK;
  return {grpc::StatusCode::RESOURCE_EXHAUSTED,
          "the reply would be " + std::to_string(bytes) + " bytes, over the message limit of " +
              std::to_string(limit) + "; ask for a smaller tile or half floats"};
}

// Looks up the terrain and checks the tile; a non-OK status names the problem.
grpc::Status checkTile(const TerrainRegistry& terrains, const std::string& name,
                       const v1::TileId& tile, const ServedTerrain** out) {
  *out = terrains.find(name);
  if (!*out) return unknownTerrain(name);
  const ServedTerrain& t = **out;
  if (tile.level() < 0 || tile.level() >= t.levels())
    return invalid("level " + std::to_string(tile.level()) + " out of range [0, " +
                   std::to_string(t.levels()) + ")");
  if (tile.x() < 0 || tile.x() >= t.tilesX(tile.level()) || tile.y() < 0 ||
      tile.y() >= t.tilesY(tile.level()))
    return invalid("tile (" + std::to_string(tile.x()) + ", " + std::to_string(tile.y()) +
                   ") out of range at level " + std::to_string(tile.level()) + ": " +
                   std::to_string(t.tilesX(tile.level())) + " x " +
                   std::to_string(t.tilesY(tile.level())) + " tiles");
  return grpc::Status::OK;
}

void fillInfo(const ServedTerrain& t, v1::TerrainInfo* info) {
  const LevelShape& f = t.shape(0);
  info->set_name(t.name());
  info->set_width(f.width);
  info->set_height(f.height);
  info->set_cell_size_x(f.dx);
  info->set_cell_size_y(f.dy);
  info->set_crs_wkt(t.georef().wkt);
  for (double g : t.georef().geotransform) info->add_geotransform(g);
  info->set_tile_size(t.tileSize());
  info->set_levels(t.levels());
  info->set_version(t.version());
  info->set_tiles_x(t.tilesX(0));
  info->set_tiles_y(t.tilesY(0));
  info->set_min_height(t.minHeight());
  info->set_max_height(t.maxHeight());
  info->set_convergence_deg(t.convergenceDeg());
  info->set_edit_digest(t.editDigest());
  for (int level = 0; level < t.levels(); ++level) {
    v1::LevelTiling* l = info->add_level_tiling();
    l->set_width(t.shape(level).width);
    l->set_height(t.shape(level).height);
    l->set_tiles_x(t.tilesX(level));
    l->set_tiles_y(t.tilesY(level));
  }
}


}  // namespace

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

namespace {

// A horizon tile's angles (bytes or half floats) and normals, from the cached geometry.
void fillHorizonTile(GeometryCache& cache_, const ServedTerrain* terrain,
                     const v1::GetHorizonTileRequest* request, v1::HorizonTile* response) {
  const v1::TileId& id = request->tile();
  const GeometryCache::Result cached = cache_.get(*terrain, id.level(), id.x(), id.y());
  const auto& g = cached.geometry;
  const Window w = terrain->tileWindow(id.level(), id.x(), id.y());
  *response->mutable_tile() = request->tile();
  response->set_width(w.w);
  response->set_height(w.h);
  response->set_directions(g->directions);
  response->set_terrain_version(cached.version);
  std::string& angles = *response->mutable_angles();
  const std::size_t n = static_cast<std::size_t>(w.w) * w.h;
  angles.resize(n * g->directions * (request->half_float() ? 2 : 1));
  std::string& normals = *response->mutable_normals();
  normals.resize(n * 3 * sizeof(float));
  for (int k = 0; k < g->directions; ++k)
    for (int r = 0; r < w.h; ++r)
      for (int c = 0; c < w.w; ++c) {
        const std::size_t src =
            static_cast<std::size_t>(w.y0 - cached.y0 + r) * g->width + w.x0 - cached.x0 + c;
        const std::size_t dst = static_cast<std::size_t>(r) * w.w + c;
        const float a = g->horizons.plane(k)[src];
        if (request->half_float()) {
          const std::uint16_t bits = halfBits(a);
          std::memcpy(&angles[(k * n + dst) * 2], &bits, 2);
        } else {
          const double q = std::isfinite(a) ? std::round((degrees(a) + 90) * 255 / 180) : 0;
          angles[k * n + dst] = static_cast<char>(static_cast<std::uint8_t>(std::clamp(q, 0.0, 255.0)));
        }
        if (k == 0) std::memcpy(&normals[dst * 12], &g->normals[src], 12);
      }
}

}  // namespace

namespace {

// The client of a call: its peer address without the port ("ipv4:10.0.0.7", "ipv6:[::1]").
std::string clientOf(const grpc::ServerContextBase& context) {
  const std::string peer = context.peer();
  const auto colon = peer.rfind(':');
  const auto first = peer.find(':');
  return colon != std::string::npos && colon != first ? peer.substr(0, colon) : peer;
}

// A call answered at once, without work on a worker.
grpc::ServerUnaryReactor* answered(grpc::CallbackServerContext* context, const grpc::Status& s) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(s);
  return reactor;
}

// A stream refused before it started.
template <class T>
class Refused final : public grpc::ServerWriteReactor<T> {
 public:
  explicit Refused(const grpc::Status& s) { this->Finish(s); }
  void OnDone() override { delete this; }
};

const grpc::Status kShuttingDown{grpc::StatusCode::UNAVAILABLE, "the server is shutting down"};

}  // namespace

TileService::TileService(TerrainRegistry& terrains, GeometryCache& cache,
                         WorkerPool& workers, ServiceLimits limits, RequestLog::Sink log)
    : terrains_(terrains), cache_(cache), workers_(workers), limits_(limits),
      log_(std::move(log)) {}

grpc::ServerUnaryReactor* TileService::ListTerrains(grpc::CallbackServerContext* context,
                                                    const v1::ListTerrainsRequest*,
                                                    v1::ListTerrainsResponse* response) {
  const std::uint64_t requestId = log_.nextId();
  std::string detail;
  for (const ServedTerrain* t : terrains_.all()) fillInfo(*t, response->add_terrains());
  log_.write({"ListTerrains", "", 0, grpc::Status::OK, 0, requestId, detail});
  return answered(context, grpc::Status::OK);
}

grpc::ServerUnaryReactor* TileService::GetTerrain(grpc::CallbackServerContext* context,
                                                  const v1::GetTerrainRequest* request,
                                                  v1::TerrainInfo* response) {
  const std::uint64_t requestId = log_.nextId();
  std::string detail;
  const ServedTerrain* t = terrains_.find(request->terrain());
  grpc::Status s = grpc::Status::OK;
  if (!t)
    s = unknownTerrain(request->terrain());
  else
    fillInfo(*t, response);
  log_.write({"GetTerrain", request->terrain(), 0, s, 0, requestId, detail});
  return answered(context, s);
}

// A unary call whose work runs on a worker: admitted per client, queued in the client's turn,
// dropped unrun when the caller goes or its deadline passes first, finished by the worker.
class TileService::UnaryJob final : public grpc::ServerUnaryReactor {
 public:
  using Work = std::function<grpc::Status(std::uint64_t id, std::string& detail)>;
  UnaryJob(TileService& service, grpc::CallbackServerContext* context, const char* rpc,
           std::string terrain, std::uint64_t id, Work work)
      : service_(service), context_(context), rpc_(rpc), terrain_(std::move(terrain)), id_(id),
        t0_(Clock::now()), work_(std::move(work)) {
    grpc::Status s = service_.openUnary(*context_, slot_);
    if (s.ok() && !service_.workers_.trySubmit([this] { run(); }, clientOf(*context_), id_))
      s = {grpc::StatusCode::RESOURCE_EXHAUSTED,
           "the server's work queue is full; try again later"};
    if (!s.ok()) end(s);
  }
  // A queued job is taken out and the call ends now; a running one ends when done.
  void OnCancel() override {
    if (service_.workers_.cancel(id_) == 0) return;
    ++service_.dropped_;
    end({grpc::StatusCode::CANCELLED, "cancelled before a worker took it"});
  }
  void OnDone() override { delete this; }

 private:
  void run() {
    if (context_->IsCancelled()) {
      ++service_.dropped_;
      return end({grpc::StatusCode::CANCELLED, "cancelled before a worker took it"});
    }
    if (context_->deadline() <= std::chrono::system_clock::now()) {
      ++service_.dropped_;
      return end({grpc::StatusCode::DEADLINE_EXCEEDED, "the deadline passed in the queue"});
    }
    const grpc::Status s = work_(id_, detail_);
    if (context_->IsCancelled()) ++service_.abandoned_;
    end(s);
  }
  void end(const grpc::Status& s) {
    slot_.reset();
    service_.log_.write({rpc_, terrain_, s.ok() ? 1 : 0, s, since(t0_), id_, detail_});
    Finish(s);
  }
  TileService& service_;
  grpc::CallbackServerContext* context_;
  const char* rpc_;
  std::string terrain_;
  std::uint64_t id_;
  Clock::time_point t0_;
  Work work_;
  std::string detail_;
  std::optional<Slot> slot_;
};

grpc::ServerUnaryReactor* TileService::onWorker(grpc::CallbackServerContext* context,
                                                const char* rpc, const std::string& terrain,
                                                UnaryJob::Work work) {
  return new UnaryJob(*this, context, rpc, terrain, log_.nextId(), std::move(work));
}

grpc::ServerUnaryReactor* TileService::refused(grpc::CallbackServerContext* context,
                                               const char* rpc, const std::string& terrain,
                                               const grpc::Status& s) {
  log_.write({rpc, terrain, 0, s, 0, log_.nextId(), ""});
  return answered(context, s);
}

grpc::ServerUnaryReactor* TileService::GetLightmap(grpc::CallbackServerContext* context,
                                                   const v1::GetLightmapRequest* request,
                                                   v1::LightmapTile* response) {
  const ServedTerrain* terrain = nullptr;
  grpc::Status s = checkTile(terrains_, request->terrain(), request->tile(), &terrain);
  TileRequest tileRequest;
  if (s.ok()) {
    try {
      tileRequest = tileRequestFrom(request->lighting(), terrain);
    } catch (const InvalidInput& e) {
      s = invalid(e.what());
    }
  }
  if (!s.ok()) return refused(context, "GetLightmap", request->terrain(), s);
  return onWorker(context, "GetLightmap", request->terrain(),
                  [=, this](std::uint64_t id, std::string& detail) -> grpc::Status {
    const v1::TileId& tile = request->tile();
    const TileJob job = jobFor(*terrain, {tile.level(), tile.x(), tile.y()}, 0,
                               degrees(tileRequest.lighting.sun_azimuth),
                               degrees(tileRequest.lighting.sun_elevation),
                               request->lighting().time());
    try {
      computeTile(*terrain, cache_, tileRequest, job, limits_.replica, *response);
      ++computed_;
    } catch (const std::exception& e) {
      return failedTile(e, id, detail);
    }
    return checkSize(*response, limits_.max_message_bytes);
  });
}

grpc::ServerUnaryReactor* TileService::GetHorizonTile(grpc::CallbackServerContext* context,
                                                      const v1::GetHorizonTileRequest* request,
                                                      v1::HorizonTile* response) {
  const ServedTerrain* terrain = nullptr;
  const grpc::Status s = checkTile(terrains_, request->terrain(), request->tile(), &terrain);
  if (!s.ok()) return refused(context, "GetHorizonTile", request->terrain(), s);
  return onWorker(context, "GetHorizonTile", request->terrain(),
                  [=, this](std::uint64_t id, std::string& detail) -> grpc::Status {
    try {
      fillHorizonTile(cache_, terrain, request, response);
    } catch (const std::exception& e) {
      return failedTile(e, id, detail);
    }
    return checkSize(*response, limits_.max_message_bytes);
  });
}

// The work is in sky_table.cpp; a worker runs it, admitted like the other unary calls.
grpc::ServerUnaryReactor* TileService::GetSkyTable(grpc::CallbackServerContext* context,
                                                   const v1::GetSkyTableRequest* request,
                                                   v1::SkyTable* response) {
  return onWorker(context, "GetSkyTable", request->terrain(),
                  [=, this](std::uint64_t, std::string&) {
    return fillSkyTable(terrains_, limits_.max_steps, limits_.max_message_bytes, *request, response);
  });
}

grpc::ServerUnaryReactor* TileService::GetElevationTile(grpc::CallbackServerContext* context,
                                                        const v1::GetElevationTileRequest* request,
                                                        v1::ElevationTile* response) {
  const std::uint64_t requestId = log_.nextId();
  std::string detail;
  const ServedTerrain* terrain = nullptr;
  grpc::Status s = checkTile(terrains_, request->terrain(), request->tile(), &terrain);
  if (s.ok()) try {
    const Window w = terrain->tileWindow(request->tile().level(), request->tile().x(),
                                         request->tile().y());
    std::uint64_t version = 0;
    const Heightfield f = terrain->heights(request->tile().level(), w, &version);
    *response->mutable_tile() = request->tile();
    response->set_width(w.w);
    response->set_height(w.h);
    response->set_cell_size_x(f.dx());
    response->set_cell_size_y(f.dy());
    response->set_terrain_version(version);
    for (int r = 0; r < w.h; ++r)
      for (int c = 0; c < w.w; ++c)
        response->add_heights(f.isVoid(c, r) ? NAN : f.at(c, r));
  } catch (const std::exception& e) {
    s = failedTile(e, requestId, detail);
  }
  if (s.ok()) s = checkSize(*response, limits_.max_message_bytes);
  log_.write({"GetElevationTile", request->terrain(), s.ok() ? 1 : 0, s, 0, requestId, detail});
  return answered(context, s);
}

grpc::Status TileService::authorise(const grpc::ServerContextBase& context) const {
  if (limits_.auth_token.empty()) {
    if (limits_.open_mutations) return grpc::Status::OK;
    return {grpc::StatusCode::PERMISSION_DENIED,
            "this server takes no edits or cache clears: it was started without "
            "--auth-token-file (or --allow-open-mutations)"};
  }
  const auto& metadata = context.client_metadata();
  const auto it = metadata.find("authorization");
  const std::string expected = "Bearer " + limits_.auth_token;
  const std::string given = it == metadata.end() ? "" : std::string(it->second.data(), it->second.size());
  // Constant time in the token: every byte is compared whatever the first mismatch.
  unsigned char diff = given.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < expected.size(); ++i)
    diff |= static_cast<unsigned char>(expected[i] ^ (i < given.size() ? given[i] : 0));
  if (diff != 0)
    return {grpc::StatusCode::UNAUTHENTICATED, "this call needs authorization: Bearer <token>"};
  return grpc::Status::OK;
}


grpc::ServerUnaryReactor* TileService::ClearCache(grpc::CallbackServerContext* context,
                                                  const v1::ClearCacheRequest* request,
                                                  v1::ClearCacheResponse* response) {
  const std::uint64_t requestId = log_.nextId();
  std::string detail;
  grpc::Status s = authorise(*context);
  if (s.ok() && !request->terrain().empty() && !terrains_.find(request->terrain()))
    s = unknownTerrain(request->terrain());
  if (s.ok()) response->set_entries_dropped(cache_.clear(request->terrain()));
  log_.write({"ClearCache", request->terrain(), 0, s, 0, requestId, detail});
  return answered(context, s);
}

grpc::Status TileService::openSlot(const grpc::ServerContextBase& context,
                                   std::map<std::string, int>& counts, int limit,
                                   const char* what, std::optional<Slot>& slot) {
  const std::string client = clientOf(context);
  std::lock_guard lock(streamsMutex_);
  int& open = counts[client];
  if (open >= limit)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "client " + client + " already has " + std::to_string(open) + " " + what};
  ++open;
  slot.emplace(*this, counts, client);
  return grpc::Status::OK;
}

grpc::Status TileService::openStream(const grpc::ServerContextBase& context,
                                     std::optional<Slot>& slot) {
  return openSlot(context, streams_, limits_.max_streams_per_client,
                  "streams open, the limit (--max-streams-per-client)", slot);
}

grpc::Status TileService::openUnary(const grpc::ServerContextBase& context,
                                    std::optional<Slot>& slot) {
  return openSlot(context, unary_, limits_.max_unary_per_client,
                  "calls in progress, the limit (max_unary_per_client)", slot);
}

TileService::Slot::~Slot() {
  std::lock_guard lock(service_.streamsMutex_);
  auto it = counts_.find(client_);
  if (it != counts_.end() && --it->second <= 0) counts_.erase(it);
}

grpc::ServerUnaryReactor* TileService::DeformTerrain(grpc::CallbackServerContext* context,
                                                     const v1::DeformTerrainRequest* request,
                                                     v1::TerrainChange* response) {
  return answered(context, deform(*context, *request, response));
}

grpc::Status TileService::deform(const grpc::ServerContextBase& context,
                                 const v1::DeformTerrainRequest& request,
                                 v1::TerrainChange* response) {
  const std::uint64_t requestId = log_.nextId();
  std::string detail;
  const auto t0 = Clock::now();
  grpc::Status s = authorise(context);
  if (s.ok() && !v1::DeformMode_IsValid(request.mode()))
    s = invalid("mode: unknown deform mode " + std::to_string(request.mode()));
  ServedTerrain* terrain = s.ok() ? terrains_.find(request.terrain()) : nullptr;
  if (s.ok() && !terrain)
    s = unknownTerrain(request.terrain());
  if (s.ok() && terrain->windowed())
    s = {grpc::StatusCode::FAILED_PRECONDITION,
         "terrain '" + shownName(request.terrain()) +
             "' is served windowed from its raster and cannot be edited; edit the raster"};
  const long samples = static_cast<long>(request.width()) * request.height();
  if (s.ok() && (request.width() <= 0 || request.height() <= 0))
    s = invalid("width and height must be > 0");
  // In 64 bits: x0 + width must not overflow on its way into the rectangle.
  if (s.ok() && (request.x0() < 0 || request.y0() < 0 ||
                 static_cast<long>(request.x0()) + request.width() > terrain->shape(0).width ||
                 static_cast<long>(request.y0()) + request.height() > terrain->shape(0).height))
    s = invalid("rectangle at (" + std::to_string(request.x0()) + ", " +
                std::to_string(request.y0()) + ") of " + std::to_string(request.width()) +
                " x " + std::to_string(request.height()) + " is outside the " +
                std::to_string(terrain->shape(0).width) + " x " +
                std::to_string(terrain->shape(0).height) + " terrain");
  if (s.ok() && samples > static_cast<long>(limits_.max_edit_samples))
    s = {grpc::StatusCode::RESOURCE_EXHAUSTED,
         std::to_string(samples) + " samples in one edit, over the limit of " +
             std::to_string(limits_.max_edit_samples)};
  if (!s.ok()) {
    log_.write({"DeformTerrain", request.terrain(), 0, s, since(t0), requestId, detail});
    return s;
  }
  HeightEdit edit;
  edit.rect = {request.x0(), request.y0(), request.x0() + request.width(),
               request.y0() + request.height()};
  edit.mode = request.mode() == v1::DEFORM_MODE_ADD ? EditMode::kAdd : EditMode::kSet;
  edit.values.assign(request.heights().begin(), request.heights().end());
  const LightingParams defaults;
  EditReport report;
  {
    // Edits one at a time, so that the feed sees versions in order.
    std::lock_guard lock(editMutex_);
    if (request.expected_version() != 0 && request.expected_version() != terrain->version()) {
      s = {grpc::StatusCode::FAILED_PRECONDITION,
           "terrain '" + shownName(request.terrain()) + "' is at version " +
               std::to_string(terrain->version()) + ", not " +
               std::to_string(request.expected_version())};
    } else {
      try {
        report = editTerrain(*terrain, cache_, edit, defaults.interreflection_radius);
      } catch (const InvalidInput& e) {
        s = invalid(e.what());
      } catch (const std::exception& e) {
        s = {grpc::StatusCode::INTERNAL, std::string("edit failed: ") + e.what()};
      }
    }
    if (s.ok()) {
      response->set_terrain(terrain->name());
      response->set_version(report.version);
      response->set_edit_digest(report.digest);
      for (const TileRef& t : report.invalidated) {
        v1::TileId* id = response->add_invalidated();
        id->set_level(t.level);
        id->set_x(t.x);
        id->set_y(t.y);
      }
      response->set_texels_recomputed(static_cast<std::int64_t>(report.texelsRecomputed));
      response->set_texels_changed(static_cast<std::int64_t>(report.texelsChanged));
      response->set_seconds(report.seconds);
      changes_.publish(*response);
    }
  }
  log_.write({"DeformTerrain", request.terrain(), response->invalidated_size(), s, since(t0), requestId, detail});
  return s;
}

namespace {

// What both streams share: one write at a time, the status they end with set once, and
// Finish as the last thing a reaction does (after it the reactor may be gone).
template <class T>
class StreamReactor : public grpc::ServerWriteReactor<T> {
 public:
  void OnWriteDone(bool ok) override {
    std::unique_lock lock(mutex_);
    writing_ = false;
    if (ok)
      ++written_;
    else
      end({grpc::StatusCode::CANCELLED, "the client went away"});
    step(lock);
  }
  void OnCancel() override {
    std::unique_lock lock(mutex_);
    end({grpc::StatusCode::CANCELLED, "cancelled by the client or its deadline"});
    step(lock);
  }

 protected:
  // Does what the stream's state calls for: write, or finish. Called under `lock`, as the
  // last thing a reaction does.
  virtual void step(std::unique_lock<std::mutex>& lock) = 0;
  void end(const grpc::Status& s) {
    if (ending_) return;
    ending_ = true;
    status_ = s;
  }
  void write(T message) {
    current_ = std::move(message);
    writing_ = true;
    this->StartWrite(&current_);
  }
  // Logs `record` with the status the stream ends with, then ends it.
  void finish(std::unique_lock<std::mutex>& lock, RequestLog& log, RequestRecord record) {
    finished_ = true;
    record.status = status_;
    record.tiles = written_;
    log.write(record);
    lock.unlock();
    this->Finish(record.status);
  }

  std::mutex mutex_;
  T current_;  // guarded by mutex_: the write in flight
  bool writing_ = false, ending_ = false, finished_ = false;  // guarded by mutex_
  int written_ = 0;                                           // guarded by mutex_
  grpc::Status status_;  // guarded by mutex_: what the stream ends with
};

}  // namespace

// One StreamLightmaps call. It keeps up to `window_` of its tiles queued, running or waiting
// to be written; each finished tile starts a write if none is in flight, each finished write
// starts the next and queues more. It ends when every tile is written, on cancel (its queued
// jobs are taken out at once), on a failed tile, or after the shutdown grace.
class TileService::LightmapStream final : public StreamReactor<v1::LightmapTile> {
 public:
  LightmapStream(TileService& service, grpc::CallbackServerContext* context, std::uint64_t id,
                 Clock::time_point t0, const v1::StreamLightmapsRequest& request,
                 const ServedTerrain* terrain, TileRequest tileRequest,
                 std::vector<TileJob> jobs)
      : service_(service), id_(id), t0_(t0), terrainName_(request.terrain()),
        client_(clientOf(*context)), terrain_(terrain),
        request_(std::move(tileRequest)), jobs_(std::move(jobs)),
        window_(2 * static_cast<std::size_t>(std::max(1, service.workers_.workers()))) {
    const grpc::Status s = service_.openStream(*context, slot_);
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
  void poke() {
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
    v1::LightmapTile tile;
    grpc::Status failed;
    std::string detail;
    try {
      computeTile(*terrain_, service_.cache_, request_, jobs_[i], service_.limits_.replica, tile);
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
               std::to_string(jobs_.size()) + " tiles were sent"});
    while (!ending_ && next_ < jobs_.size() && outstanding_ + done_.size() < window_) {
      if (!service_.workers_.submit([this, i = next_] { run(i); }, client_, id_)) {
        end(kShuttingDown);
        break;
      }
      ++outstanding_;
      ++next_;
    }
    if (!ending_ && !writing_ && !done_.empty()) {
      v1::LightmapTile tile = std::move(done_.front());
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
    const bool allWritten = next_ == jobs_.size() && done_.empty();
    if (finished_ || writing_ || outstanding_ > 0 || (!ending_ && !allWritten)) return;
    finish(lock, service_.log_, {"StreamLightmaps", terrainName_, 0, {}, since(t0_), id_, detail_});
  }

  TileService& service_;
  const std::uint64_t id_;
  const Clock::time_point t0_;
  const std::string terrainName_, client_;
  const ServedTerrain* terrain_;
  const TileRequest request_;
  const std::vector<TileJob> jobs_;
  const std::size_t window_;
  std::optional<Slot> slot_;
  std::size_t next_ = 0;               // guarded by mutex_: the next job to queue
  int outstanding_ = 0;                // guarded by mutex_: jobs queued or running
  std::deque<v1::LightmapTile> done_;  // guarded by mutex_: finished, not yet written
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
  return new LightmapStream(*this, context, requestId, t0, *request, terrain,
                            std::move(tileRequest), std::move(jobs));
}

// One WatchTerrain call: subscribed to the feed, it writes each change as it comes (the
// backlog first), one write at a time, and ends on cancel or when the feed closes.
class TileService::TerrainWatch final : public StreamReactor<v1::TerrainChange> {
 public:
  TerrainWatch(TileService& service, grpc::CallbackServerContext* context, std::uint64_t id,
               Clock::time_point t0, const std::string& terrain, std::uint64_t since)
      : service_(service), id_(id), t0_(t0), terrain_(terrain) {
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
  if (!terrain) s = unknownTerrain(request->terrain());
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

void TileService::beginShutdown(std::chrono::milliseconds grace) {
  shutdownAt_ = (Clock::now() + grace).time_since_epoch().count();
  shuttingDown_ = true;
  changes_.close();
  // Streams check the time at each finished tile and write; without grace, end them now.
  if (grace.count() <= 0) {
    std::lock_guard lock(streamsMutex_);
    for (LightmapStream* s : open_) s->poke();
  }
}

}  // namespace terralux::service
