#include "service/tile_service.h"

#include <chrono>
#include <cmath>
#include <cstring>
#include <span>
#include <stdexcept>
#include <cstdio>
#include <memory>
#include <mutex>

#include "engine/sky.h"
#include "engine/window_lighting.h"
#include "geo/sun_position.h"
#include "service/call_bounds.h"
#include "service/horizon_tile.h"
#include "service/rpc_status.h"
#include "service/sky_table.h"
#include "service/terrain_edits.h"
#include "service/tile_compute.h"
#include "service/tile_encoding.h"

namespace terralux::service {

namespace {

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
  info->set_min_height(t.hasHeights() ? t.minHeight() : NAN);
  info->set_max_height(t.hasHeights() ? t.maxHeight() : NAN);
  info->set_convergence_deg(t.convergenceDeg());
  info->set_edit_digest(t.editDigest());
  info->set_fills_voids(!t.windowed());
  for (int level = 0; level < t.levels(); ++level) {
    v1::LevelTiling* l = info->add_level_tiling();
    l->set_width(t.shape(level).width);
    l->set_height(t.shape(level).height);
    l->set_tiles_x(t.tilesX(level));
    l->set_tiles_y(t.tilesY(level));
  }
}


// A call answered at once, without work on a worker.
grpc::ServerUnaryReactor* answered(grpc::CallbackServerContext* context, const grpc::Status& s) {
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(s);
  return reactor;
}

}  // namespace

TileService::TileService(TerrainRegistry& terrains, GeometryCache& cache,
                         WorkerPool& workers, ServiceLimits limits, RequestLog::Sink log)
    : terrains_(terrains), cache_(cache), workers_(workers), limits_(limits),
      memory_(limits.memory_budget_bytes), log_(std::move(log)) {}

grpc::Status TileService::reserve(std::size_t bytes,
                                  std::optional<MemoryBudget::Reservation>& held) {
  held = memory_.reserve(bytes);
  if (held) return grpc::Status::OK;
  return {grpc::StatusCode::RESOURCE_EXHAUSTED, memory_.refusal(bytes)};
}

std::shared_ptr<const ServedTerrain> TileService::lit(const ServedTerrain& terrain,
                                                     const std::optional<geo::VoidFill>& fill) {
  if (!fill) return {std::shared_ptr<const ServedTerrain>{}, &terrain};
  return filled_.get(terrain, *fill);
}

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
    s = unknownTerrain(terrains_, request->terrain());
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
           std::string terrain, std::uint64_t id, std::size_t bytes, Work work)
      : service_(service), context_(context), rpc_(rpc), terrain_(std::move(terrain)), id_(id),
        t0_(Clock::now()), work_(std::move(work)) {
    grpc::Status s = service_.openUnary(*context_, slot_);
    if (s.ok()) s = service_.reserve(bytes, held_);
    if (s.ok() && !service_.workers_.trySubmit([this] { run(); }, clientOf(*context_), id_,
                                                context_->peer()))
      s = {grpc::StatusCode::RESOURCE_EXHAUSTED,
           "the server's work queue is full; try again later"};
    if (!s.ok()) end(s);
  }
  // A queued job is taken out and the call ends now; a running one ends when done.
  void OnCancel() override {
    if (service_.workers_.cancel(id_) == 0) return;
    ++service_.dropped_;
    if (context_->deadline() <= std::chrono::system_clock::now() + std::chrono::milliseconds(100))
      end({grpc::StatusCode::DEADLINE_EXCEEDED, "the deadline passed in the queue"});
    else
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
    grpc::Status s;
    try {
      s = work_(id_, detail_);
    } catch (const std::bad_alloc&) {
      detail_ = "out of memory";
      s = {grpc::StatusCode::RESOURCE_EXHAUSTED,
           "the server ran out of memory for this call (request " + std::to_string(id_) + ")"};
    } catch (const std::exception& e) {
      s = failedTile(e, id_, detail_);
    }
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
  // Until gRPC is done with the reply (OnDone), not only until the work is.
  std::optional<MemoryBudget::Reservation> held_;
};

grpc::ServerUnaryReactor* TileService::onWorker(grpc::CallbackServerContext* context,
                                                const char* rpc, const std::string& terrain,
                                                std::size_t bytes, UnaryJob::Work work) {
  return new UnaryJob(*this, context, rpc, terrain, log_.nextId(), bytes, std::move(work));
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
  if (s.ok()) s = checkVoidFill(*terrain, tileRequest.void_fill);
  std::size_t reply = 0;
  if (s.ok()) {
    const v1::TileId& t = request->tile();
    reply = lightmapReplyBytes(tileSamples(*terrain, t.level(), t.x(), t.y()), tileRequest.encoding,
                               tileRequest.void_fill.has_value());
    if (tileRequest.encoding != TileEncoding::kExr) s = checkSize(reply, limits_.max_message_bytes);
  }
  if (!s.ok()) return refused(context, "GetLightmap", request->terrain(), s);
  return onWorker(context, "GetLightmap", request->terrain(), unaryLightmapBytes(*terrain, reply),
                  [=, this](std::uint64_t id, std::string& detail) -> grpc::Status {
    const v1::TileId& tile = request->tile();
    const TileJob job = jobFor(*terrain, {tile.level(), tile.x(), tile.y()}, 0,
                               degrees(tileRequest.lighting.sun_azimuth),
                               degrees(tileRequest.lighting.sun_elevation),
                               request->lighting().time());
    try {
      computeTile(*lit(*terrain, tileRequest.void_fill), cache_, tileRequest, job,
                  limits_.replica, *response);
      if (tileRequest.void_fill)
        response->set_void_mask(voidMask(*terrain, tile.level(),
                                         terrain->tileWindow(tile.level(), tile.x(), tile.y())));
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
  grpc::Status s = checkTile(terrains_, request->terrain(), request->tile(), &terrain);
  std::optional<geo::VoidFill> fill;
  if (s.ok()) s = voidFillOf(*terrain, "void_fill", request->void_fill(), fill);
  std::size_t reply = 0;
  if (s.ok()) {
    const v1::TileId& t = request->tile();
    reply = horizonReplyBytes(tileSamples(*terrain, t.level(), t.x(), t.y()),
                              terrain->directions(), request->half_float(), false);
    s = checkSize(reply, limits_.max_message_bytes);
  }
  if (!s.ok()) return refused(context, "GetHorizonTile", request->terrain(), s);
  return onWorker(context, "GetHorizonTile", request->terrain(), unaryReplyBytes(reply),
                  [=, this](std::uint64_t id, std::string& detail) -> grpc::Status {
    try {
      fillHorizonTile(cache_, *lit(*terrain, fill), *request, response);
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
  std::size_t reply = 0;
  const grpc::Status s =
      checkSkyTable(terrains_, limits_.max_steps, limits_.max_message_bytes, *request, &reply);
  if (!s.ok()) return refused(context, "GetSkyTable", request->terrain(), s);
  // The reply, and the engine's whole table of one state at a time.
  const std::size_t table = static_cast<std::size_t>(terrains_.find(request->terrain())->directions()) *
                            SkySectorTable::kEntries * 6 * sizeof(float);
  return onWorker(context, "GetSkyTable", request->terrain(), unaryReplyBytes(reply) + table,
                  [=, this](std::uint64_t, std::string&) {
    return fillSkyTable(terrains_, limits_.max_steps, limits_.max_message_bytes, *request, response);
  });
}

// On a worker like the tiles: a windowed terrain's heights are read from its raster, which
// must not hold up one of gRPC's callback threads.
grpc::ServerUnaryReactor* TileService::GetElevationTile(grpc::CallbackServerContext* context,
                                                        const v1::GetElevationTileRequest* request,
                                                        v1::ElevationTile* response) {
  const ServedTerrain* terrain = nullptr;
  grpc::Status s = checkTile(terrains_, request->terrain(), request->tile(), &terrain);
  std::optional<geo::VoidFill> fill;
  if (s.ok()) s = voidFillOf(*terrain, "void_fill", request->void_fill(), fill);
  std::size_t reply = 0;
  if (s.ok()) {
    const v1::TileId& t = request->tile();
    reply = elevationReplyBytes(tileSamples(*terrain, t.level(), t.x(), t.y()));
    s = checkSize(reply, limits_.max_message_bytes);
  }
  if (!s.ok()) return refused(context, "GetElevationTile", request->terrain(), s);
  return onWorker(context, "GetElevationTile", request->terrain(), unaryReplyBytes(reply),
                  [=, this](std::uint64_t id, std::string& detail) -> grpc::Status {
    try {
      fillElevationTile(*lit(*terrain, fill), request->tile(), response);
      if (fill) {
        const v1::TileId& t = request->tile();
        response->set_void_mask(voidMask(*terrain, t.level(), terrain->tileWindow(t.level(), t.x(), t.y())));
      }
    } catch (const std::exception& e) {
      return failedTile(e, id, detail);
    }
    return grpc::Status::OK;
  });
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
    s = unknownTerrain(terrains_, request->terrain());
  if (s.ok()) {
    // Filled copies are built again, under new names; their old entries age out.
    filled_.forget(request->terrain());
    response->set_entries_dropped(cache_.clear(request->terrain()));
  }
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
    s = unknownTerrain(terrains_, request.terrain());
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

}  // namespace terralux::service
