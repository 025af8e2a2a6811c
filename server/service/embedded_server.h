// A terralux server inside the caller's process: the terrains, caches, workers and RPC service
// of terralux-server, started by the constructor and stopped by the destructor, reached on a
// loopback port or through an in-process channel with no socket at all. For integration tests
// that start a server of their own, and for programs that serve lighting themselves.
//
//   terralux::service::EmbeddedServer server;            // the demo terrain, any free port
//   terralux::client::Client c(server.target());         // or Client(server.channel())
#pragma once

#include <grpcpp/grpcpp.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "engine/executor.h"
#include "engine/terrain_generator.h"
#include "service/disk_cache.h"
#include "service/geometry_cache.h"
#include "service/terrain_loads.h"
#include "service/terrain_registry.h"
#include "service/tile_service.h"
#include "service/worker_pool.h"

namespace terralux::service {

// What terralux-server's flags set, with the same defaults.
struct EmbeddedServerSettings {
  // Rasters as "NAME=PATH" (terralux-server --terrain), loaded before the constructor
  // returns; none: the procedural demo terrain `demo` as "demo".
  std::vector<std::string> terrains;
  TerrainSpec demo;
  LoadOptions load;  // tile size, directions, when a raster is served windowed
  int workers = 0;   // tile workers and compute threads; 0: one per core
  std::size_t cache_mb = 1024;        // the horizon cache (--cache-mb)
  std::string cache_dir;              // horizons across restarts (--cache-dir); empty: none
  std::uintmax_t cache_dir_mb = 4096;  // --cache-dir-mb
  std::string horizon_method = "sweep";
  ServiceLimits limits;               // token, open mutations, per-client and memory limits
  // "HOST:PORT" to listen on, port 0 for any free one; empty: the in-process channel only.
  std::string listen = "127.0.0.1:0";
  std::shared_ptr<grpc::ServerCredentials> credentials;  // null: plaintext
  RequestLog::Sink log;  // one JSON line per request; default: stderr
};

class EmbeddedServer {
 public:
  // Loads the terrains and starts serving; throws what a load throws (geo::RasterError for
  // an unreadable raster, std::invalid_argument for a bad NAME=PATH or a name given twice)
  // and std::runtime_error when gRPC cannot listen.
  explicit EmbeddedServer(EmbeddedServerSettings settings = {});
  // Streams in flight end with UNAVAILABLE; the server stops within 2 s.
  ~EmbeddedServer();
  EmbeddedServer(const EmbeddedServer&) = delete;
  EmbeddedServer& operator=(const EmbeddedServer&) = delete;

  int port() const { return port_; }  // the port bound (0 without `listen`)
  // "HOST:PORT" for a client; empty without `listen`.
  std::string target() const;
  // A channel to this server within the process (no socket, no credentials).
  std::shared_ptr<grpc::Channel> channel();

  TerrainRegistry& terrains() { return *registry_; }
  TileService& service() { return *service_; }

 private:
  EmbeddedServerSettings settings_;
  std::shared_ptr<TerrainRegistry> registry_;
  std::unique_ptr<DiskCache> disk_;
  std::unique_ptr<ThreadPool> compute_;
  std::unique_ptr<GeometryCache> cache_;
  std::unique_ptr<WorkerPool> pool_;
  std::unique_ptr<TileService> service_;
  std::unique_ptr<grpc::Server> server_;
  int port_ = 0;
};

}  // namespace terralux::service
