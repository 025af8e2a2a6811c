// The terralux.v1.Terralux service: validates requests, computes tiles on the worker pool
// from cached level geometry, and streams them back.
#pragma once

#include <atomic>
#include <chrono>
#include <optional>

#include "engine/lightmap.h"
#include "service/change_feed.h"
#include "service/request_log.h"
#include "service/terrain_registry.h"
#include "service/worker_pool.h"
#include "terralux/v1/terralux.grpc.pb.h"

namespace terralux::service {

struct ServiceLimits {
  int max_stream_tiles = 4096;  // tiles x steps of one StreamLightmaps call
  int max_steps = 1000;         // time steps of one call
  std::string replica;          // this server's name in every tile's stats
  // Mutating RPCs (ClearCache, DeformTerrain) need "authorization: Bearer <auth_token>".
  // Without a token they are refused (PERMISSION_DENIED) unless open_mutations says that
  // anyone who reaches the server may call them: secure by default.
  std::string auth_token;
  bool open_mutations = false;
  // Streams (StreamLightmaps, WatchTerrain) one client may have open at once; a client is
  // its peer address without the port.
  int max_streams_per_client = 16;
  std::size_t max_edit_samples = std::size_t{1} << 22;  // samples of one DeformTerrain
  // The largest reply the server sends (its gRPC max send size); a larger one is refused with
  // RESOURCE_EXHAUSTED by the service itself, so that the log says what the client got.
  std::size_t max_message_bytes = std::size_t{64} << 20;
};

class TileService final : public v1::Terralux::Service {
 public:
  // `log` receives one JSON line per request (default: stderr).
  TileService(TerrainRegistry& terrains, GeometryCache& cache, WorkerPool& workers,
              ServiceLimits limits = {}, RequestLog::Sink log = {});

  grpc::Status ListTerrains(grpc::ServerContext*, const v1::ListTerrainsRequest*,
                            v1::ListTerrainsResponse*) override;
  grpc::Status GetTerrain(grpc::ServerContext*, const v1::GetTerrainRequest*,
                          v1::TerrainInfo*) override;
  grpc::Status GetLightmap(grpc::ServerContext*, const v1::GetLightmapRequest*,
                           v1::LightmapTile*) override;
  grpc::Status StreamLightmaps(grpc::ServerContext*, const v1::StreamLightmapsRequest*,
                               grpc::ServerWriter<v1::LightmapTile>*) override;
  grpc::Status GetHorizonTile(grpc::ServerContext*, const v1::GetHorizonTileRequest*,
                              v1::HorizonTile*) override;
  grpc::Status GetElevationTile(grpc::ServerContext*, const v1::GetElevationTileRequest*,
                                v1::ElevationTile*) override;
  grpc::Status ClearCache(grpc::ServerContext*, const v1::ClearCacheRequest*,
                          v1::ClearCacheResponse*) override;
  grpc::Status DeformTerrain(grpc::ServerContext*, const v1::DeformTerrainRequest*,
                             v1::TerrainChange*) override;
  grpc::Status WatchTerrain(grpc::ServerContext*, const v1::WatchTerrainRequest*,
                            grpc::ServerWriter<v1::TerrainChange>*) override;

  // Graceful shutdown: streams may go on for `grace`, then end with UNAVAILABLE and drop their
  // queued work; new streams are refused with UNAVAILABLE at once.
  void beginShutdown(std::chrono::milliseconds grace);

  // Jobs of cancelled streams that were dropped instead of computed (for tests and metrics).
  long droppedJobs() const { return dropped_.load(); }
  long computedTiles() const { return computed_.load(); }

 private:
  // OK when the call carries the bearer token, or no token is configured and mutations are
  // open; UNAUTHENTICATED for a missing or wrong token, PERMISSION_DENIED when closed.
  grpc::Status authorise(const grpc::ServerContext& context) const;
  // One open stream of a client, counted while it lives.
  class StreamSlot {
   public:
    StreamSlot(TileService& service, std::string client)
        : service_(service), client_(std::move(client)) {}
    StreamSlot(const StreamSlot&) = delete;
    StreamSlot& operator=(const StreamSlot&) = delete;
    ~StreamSlot();

   private:
    TileService& service_;
    std::string client_;
  };
  // The calling client's slot, or RESOURCE_EXHAUSTED (and no slot) over its limit.
  grpc::Status openStream(const grpc::ServerContext& context, std::optional<StreamSlot>& slot);
  TerrainRegistry& terrains_;
  GeometryCache& cache_;
  WorkerPool& workers_;
  ServiceLimits limits_;
  std::atomic<long> dropped_{0}, computed_{0};
  // steady_clock time (ns since its epoch) after which streams end; 0 while serving.
  std::atomic<std::int64_t> shutdownAt_{0};
  std::atomic<bool> shuttingDown_{false};
  ChangeFeed changes_;
  RequestLog log_;
  std::mutex streamsMutex_;
  std::map<std::string, int> streams_;  // open streams per client; guarded by streamsMutex_
  std::mutex editMutex_;                // one edit at a time, in version order for the feed
};

// The engine's lighting parameters from the API's, with defaults filled in and the sun from
// lighting.time at the terrain's centre when given; throws InvalidInput naming the bad field.
LightingParams lightingFromRequest(const v1::LightingParameters& request,
                                   const ServedTerrain* terrain = nullptr);

// A tile's lightmap from a geometry that covers it (`window` in the geometry's own samples),
// exactly as the engine computes that window of the whole geometry: it is relit with an
// apron wide enough for the interreflection box, as far as the geometry reaches. With an
// interreflection tolerance the bound is over the window's texels; `skip`, when given, says
// what became of the interreflection (Lightmap's bound and skipped).
struct InterreflectionSkip {
  double bound = 0;
  bool skipped = false;
};
std::vector<Rgb> relightTile(const LightingGeometry& level, const Window& window,
                             const LightingParams& params, bool radiance,
                             InterreflectionSkip* skip = nullptr);

}  // namespace terralux::service
