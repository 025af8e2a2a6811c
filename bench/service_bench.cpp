// The tile service's cost: tiles streamed over gRPC on loopback against the engine relighting
// the same tiles directly, cold (horizons computed) and warm, and GetLightmap latency.
// Run: build/bench/service_bench (see docs/service.md).
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>

#include "client.h"
#include "engine/terrain_generator.h"
#include "engine/window_lighting.h"
#include "service/tile_service.h"

namespace terralux::service {
namespace {

// The demo terrain (512 x 512, tiles of 128: 16 tiles at level 0) behind a real server.
struct Fixture {
  Fixture() : compute(2), cache(1u << 30, compute), pool(2, 256), service(registry, cache, pool) {
    TerrainOptions o;
    o.tile_size = 128;
    registry.add(makeDemoTerrain("demo", TerrainSpec{}, o));
    grpc::ServerBuilder b;
    b.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    b.RegisterService(&service);
    server = b.BuildAndStart();
    client = std::make_unique<client::Client>("127.0.0.1:" + std::to_string(port));
  }
  TerrainRegistry registry;
  ThreadPool compute;
  GeometryCache cache;
  WorkerPool pool;
  TileService service;
  std::unique_ptr<grpc::Server> server;
  std::unique_ptr<client::Client> client;
  int port = 0;
};

Fixture& fixture() {
  static Fixture f;
  return f;
}

v1::StreamLightmapsRequest allTiles() {
  v1::StreamLightmapsRequest r;
  r.set_terrain("demo");
  r.set_x1(3);
  r.set_y1(3);
  r.mutable_lighting()->mutable_sun()->set_azimuth_deg(135);
  r.mutable_lighting()->mutable_sun()->set_elevation_deg(35);
  return r;
}

// The 16 tiles relit and encoded by the engine directly, on the same two threads.
void BM_EngineDirectWarm(benchmark::State& state) {
  Fixture& f = fixture();
  const ServedTerrain& t = *f.registry.find("demo");
  const auto g = f.cache.get(t, 0, 0, 0).geometry;  // in memory: the whole level
  const LightingParams p = lightingFromRequest(allTiles().lighting());
  for (auto _ : state) {
    f.compute.parallelFor(16, [&](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i) {
        const Window w = t.tileWindow(0, static_cast<int>(i % 4), static_cast<int>(i / 4));
        benchmark::DoNotOptimize(
            relightWindow(*g, {w.x0, w.y0, w.x0 + w.w, w.y0 + w.h}, p).irradiance.data());
      }
    });
  }
  state.SetItemsProcessed(state.iterations() * 16);
}

void BM_ServiceStreamWarm(benchmark::State& state) {
  Fixture& f = fixture();
  const auto req = allTiles();
  for (auto _ : state) {
    int n = 0;
    const grpc::Status s = f.client->streamLightmaps(req, [&](const v1::LightmapTile&) { ++n; });
    if (!s.ok() || n != 16) state.SkipWithError("stream failed");
  }
  state.SetItemsProcessed(state.iterations() * 16);
}

// Cold: a fresh cache each time, so every stream computes the level's horizons first.
void BM_ServiceStreamCold(benchmark::State& state) {
  Fixture& f = fixture();
  for (auto _ : state) {
    state.PauseTiming();
    GeometryCache fresh(1u << 30, f.compute);
    TileService cold(f.registry, fresh, f.pool);
    grpc::ServerBuilder b;
    int port = 0;
    b.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    b.RegisterService(&cold);
    auto server = b.BuildAndStart();
    client::Client c("127.0.0.1:" + std::to_string(port));
    state.ResumeTiming();
    int n = 0;
    c.streamLightmaps(allTiles(), [&](const v1::LightmapTile&) { ++n; });
    state.PauseTiming();
    server->Shutdown();
    state.ResumeTiming();
  }
  state.SetItemsProcessed(state.iterations() * 16);
}

// GetLightmap of one warm tile: latency percentiles over 200 calls per repetition.
void BM_GetLightmapWarmLatency(benchmark::State& state) {
  Fixture& f = fixture();
  v1::GetLightmapRequest req;
  req.set_terrain("demo");
  *req.mutable_lighting() = allTiles().lighting();
  std::vector<double> ms;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    v1::LightmapTile tile;
    f.client->getLightmap(req, tile);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                     .count());
  }
  std::sort(ms.begin(), ms.end());
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
}

BENCHMARK(BM_EngineDirectWarm)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);
BENCHMARK(BM_ServiceStreamWarm)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);
BENCHMARK(BM_ServiceStreamCold)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK(BM_GetLightmapWarmLatency)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Iterations(200);

}  // namespace
}  // namespace terralux::service

BENCHMARK_MAIN();
