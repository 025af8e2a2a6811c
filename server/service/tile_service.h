// The terralux.v1.Terralux service: validates requests, computes tiles on the worker pool
// from cached level geometry, and streams them back.
#pragma once

#include <atomic>
#include <chrono>
#include <functional>
#include <map>
#include <set>
#include <optional>

#include "engine/lightmap.h"
#include "service/change_feed.h"
#include "service/filled_terrains.h"
#include "service/request_log.h"
#include "service/request_translation.h"
#include "service/geometry_cache.h"
#include "service/memory_budget.h"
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
  // Unary calls that wait for a worker (GetLightmap, GetHorizonTile) one client may have in
  // progress at once; more are refused with RESOURCE_EXHAUSTED at once.
  int max_unary_per_client = 64;
  std::size_t max_edit_samples = std::size_t{1} << 22;  // samples of one DeformTerrain
  // The largest reply the server sends (its gRPC max send size); a larger one is refused with
  // RESOURCE_EXHAUSTED by the service itself, so that the log says what the client got.
  std::size_t max_message_bytes = std::size_t{64} << 20;
  // What calls in progress may hold together, every client's (memory_budget.h).
  std::size_t memory_budget_bytes = std::size_t{512} << 20;
};

class TileService final : public v1::Terralux::CallbackService {
 public:
  // `log` receives one JSON line per request (default: stderr).
  TileService(TerrainRegistry& terrains, GeometryCache& cache, WorkerPool& workers,
              ServiceLimits limits = {}, RequestLog::Sink log = {});

  // Cheap calls finish inline; GetLightmap and GetHorizonTile finish from the worker that
  // computed them; the streams' writes are driven by finished tiles and changes.
  grpc::ServerUnaryReactor* ListTerrains(grpc::CallbackServerContext*,
                                         const v1::ListTerrainsRequest*,
                                         v1::ListTerrainsResponse*) override;
  grpc::ServerUnaryReactor* GetTerrain(grpc::CallbackServerContext*,
                                       const v1::GetTerrainRequest*, v1::TerrainInfo*) override;
  grpc::ServerUnaryReactor* GetLightmap(grpc::CallbackServerContext*,
                                        const v1::GetLightmapRequest*,
                                        v1::LightmapTile*) override;
  grpc::ServerWriteReactor<v1::LightmapTile>* StreamLightmaps(
      grpc::CallbackServerContext*, const v1::StreamLightmapsRequest*) override;
  grpc::ServerUnaryReactor* GetHorizonTile(grpc::CallbackServerContext*,
                                           const v1::GetHorizonTileRequest*,
                                           v1::HorizonTile*) override;
  grpc::ServerWriteReactor<v1::HorizonTile>* StreamHorizonTiles(
      grpc::CallbackServerContext*, const v1::StreamHorizonTilesRequest*) override;
  grpc::ServerUnaryReactor* GetSkyTable(grpc::CallbackServerContext*,
                                        const v1::GetSkyTableRequest*, v1::SkyTable*) override;
  grpc::ServerUnaryReactor* GetElevationTile(grpc::CallbackServerContext*,
                                             const v1::GetElevationTileRequest*,
                                             v1::ElevationTile*) override;
  grpc::ServerUnaryReactor* ClearCache(grpc::CallbackServerContext*,
                                       const v1::ClearCacheRequest*,
                                       v1::ClearCacheResponse*) override;
  grpc::ServerUnaryReactor* DeformTerrain(grpc::CallbackServerContext*,
                                          const v1::DeformTerrainRequest*,
                                          v1::TerrainChange*) override;
  grpc::ServerWriteReactor<v1::TerrainChange>* WatchTerrain(
      grpc::CallbackServerContext*, const v1::WatchTerrainRequest*) override;

  // DeformTerrain's work without gRPC's reactor (the fuzz target calls it). Not an overload
  // of DeformTerrain: that would override the generated synchronous method.
  grpc::Status deform(const grpc::ServerContextBase& context,
                      const v1::DeformTerrainRequest& request, v1::TerrainChange* response);

  // Graceful shutdown: streams may go on for `grace`, then end with UNAVAILABLE and drop their
  // queued work; new streams are refused with UNAVAILABLE at once.
  void beginShutdown(std::chrono::milliseconds grace);

  // Jobs dropped instead of computed because their caller had gone (cancelled, past its
  // deadline, shut down), for tests and metrics.
  long droppedJobs() const { return dropped_.load(); }
  long computedTiles() const { return computed_.load(); }
  // Tiles computed whose caller had gone by the time they were done (cancelled or past its
  // deadline while a worker ran it): work a caller can waste, for the load measurements.
  long abandonedTiles() const { return abandoned_.load(); }
  // The memory that calls in progress hold, for tests and the shutdown's summary.
  const MemoryBudget& memory() const { return memory_; }
  // The request log, for what the server's interceptors report (unparseable_requests.h).
  RequestLog& requestLog() { return log_; }

 private:
  // A stream of tiles made on the workers (StreamLightmaps, StreamHorizonTiles); open ones
  // are poked at shutdown.
  struct OpenStream {
    virtual void poke() = 0;

   protected:
    ~OpenStream() = default;
  };
  template <class Reply>
  class TileStream;
  class TerrainWatch;
  class UnaryJob;
  // OK when the call carries the bearer token, or no token is configured and mutations are
  // open; UNAUTHENTICATED for a missing or wrong token, PERMISSION_DENIED when closed.
  grpc::Status authorise(const grpc::ServerContextBase& context) const;
  // One open stream (or unary call in progress) of a client, counted while it lives.
  class Slot {
   public:
    Slot(TileService& service, std::map<std::string, int>& counts, std::string client)
        : service_(service), counts_(counts), client_(std::move(client)) {}
    Slot(const Slot&) = delete;
    Slot& operator=(const Slot&) = delete;
    ~Slot();

   private:
    TileService& service_;
    std::map<std::string, int>& counts_;
    std::string client_;
  };
  // The calling client's slot, or RESOURCE_EXHAUSTED (and no slot) over its limit.
  grpc::Status openStream(const grpc::ServerContextBase& context, std::optional<Slot>& slot);
  grpc::Status openUnary(const grpc::ServerContextBase& context, std::optional<Slot>& slot);
  grpc::Status openSlot(const grpc::ServerContextBase& context, std::map<std::string, int>& counts,
                        int limit, const char* what, std::optional<Slot>& slot);
  // Runs `work` on a worker for the calling client, unless admission refuses it (the
  // client's limit, the queue, or `bytes` that the memory budget cannot hold); the call
  // finishes from there with the status `work` returns, logged as `rpc` with `tiles` on OK.
  grpc::ServerUnaryReactor* onWorker(grpc::CallbackServerContext* context, const char* rpc,
                                     const std::string& terrain, std::size_t bytes,
                                     std::function<grpc::Status(std::uint64_t id, std::string& detail)> work);
  // `bytes` of the memory budget for a call, or RESOURCE_EXHAUSTED naming the budget.
  grpc::Status reserve(std::size_t bytes, std::optional<MemoryBudget::Reservation>& held);
  // A call refused at once with `s`, logged.
  grpc::ServerUnaryReactor* refused(grpc::CallbackServerContext* context, const char* rpc,
                                    const std::string& terrain, const grpc::Status& s);
  // The terrain a request lights: the filled copy for a void fill, else the terrain itself.
  std::shared_ptr<const ServedTerrain> lit(const ServedTerrain& terrain,
                                           const std::optional<geo::VoidFill>& fill);
  TerrainRegistry& terrains_;
  FilledTerrains filled_;
  GeometryCache& cache_;
  WorkerPool& workers_;
  ServiceLimits limits_;
  MemoryBudget memory_;
  std::atomic<long> dropped_{0}, computed_{0}, abandoned_{0};
  // steady_clock time (ns since its epoch) after which streams end; 0 while serving.
  std::atomic<std::int64_t> shutdownAt_{0};
  std::atomic<bool> shuttingDown_{false};
  ChangeFeed changes_;
  RequestLog log_;
  std::mutex streamsMutex_;
  std::map<std::string, int> streams_;  // open streams per client; guarded by streamsMutex_
  std::map<std::string, int> unary_;    // unary calls on workers per client; same guard
  std::set<OpenStream*> open_;          // guarded by streamsMutex_, for beginShutdown
  std::mutex editMutex_;                // one edit at a time, in version order for the feed
};

}  // namespace terralux::service
