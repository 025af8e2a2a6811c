// An in-process terralux server for the service tests: a real gRPC server on a loopback
// port picked by the OS.
#pragma once

#include <grpcpp/grpcpp.h>

#include <memory>
#include <string>

#include "engine/terrain_generator.h"
#include "service/tile_service.h"

namespace terralux::service {

// The embedded terrain as these tests serve it: 200 x 200 samples, seed 11, tiles of 64
// (4 x 4 tiles at level 0) and 16 horizon directions, unless a test asks otherwise.
inline std::unique_ptr<ServedTerrain> testTerrain(int size = 200, int tileSize = 64,
                                                  int directions = 16) {
  TerrainSpec spec;
  spec.width = spec.height = size;
  spec.seed = 11;
  TerrainOptions options;
  options.tile_size = tileSize;
  options.directions = directions;
  return makeDemoTerrain("demo", spec, options);
}

struct TestServer {
  explicit TestServer(int workers = 2, ServiceLimits limits = {}, DiskCache* disk = nullptr,
                      std::unique_ptr<ServedTerrain> terrain = testTerrain(),
                      RequestLog::Sink log = {})
      : compute(2), cache(256u << 20, compute, disk), pool(workers, 64),
        service(registry, cache, pool, limits, std::move(log)) {
    registry.add(std::move(terrain));
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    builder.RegisterService(&service);
    server = builder.BuildAndStart();
  }
  ~TestServer() {
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    pool.shutdown();
  }
  std::string target() const { return "127.0.0.1:" + std::to_string(port); }
  const ServedTerrain& terrain() const { return *registry.find("demo"); }

  TerrainRegistry registry;
  ThreadPool compute;
  GeometryCache cache;
  WorkerPool pool;
  TileService service;
  std::unique_ptr<grpc::Server> server;
  int port = 0;
};

}  // namespace terralux::service
