// The tile service's cost: tiles streamed over gRPC on loopback against the same work done
// without the service (BM_EngineSameWorkWarm), cold (horizons computed) and warm, and
// GetLightmap latency.
// Run: build/bench/service_bench (see docs/service.md).
#include <benchmark/benchmark.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <ctime>
#include <functional>
#include <mutex>
#include <stdexcept>

#include "client.h"
#include "engine/math.h"
#include "engine/terrain_generator.h"
#include "service/request_translation.h"
#include "service/tile_compute.h"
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

// CPU seconds of the whole process (server, client and every thread): on a shared machine,
// wall time measures the neighbours as much as us; CPU time per tile is what the work costs.
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Reports the process's CPU milliseconds per tile of the timed loop (from cpu0 on).
void cpuPerTile(benchmark::State& state, double cpu0, int tilesPerIteration) {
  state.counters["cpu_ms_per_tile"] =
      (processCpuSeconds() - cpu0) * 1000 / static_cast<double>(state.iterations() * tilesPerIteration);
}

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

// One tile of the service's work without the service: computeTile itself (the function the
// service's workers run), on a request and job made as the service makes them. What is left
// out is what the service adds: gRPC, the reactors, the scheduler's queues and the request log.
void sameWorkTile(const ServedTerrain& t, GeometryCache& cache, const TileRequest& request,
                  int x, int y, v1::LightmapTile& out) {
  const TileJob job = jobFor(t, TileRef{0, x, y}, 0, 135, 35, "");
  computeTile(t, cache, request, job, "", out);
  benchmark::DoNotOptimize(out.ByteSizeLong());
}

// The baseline: the 16 tiles of BM_ServiceStreamWarm computed by sameWorkTile on the
// service's own worker pool, taken as a stream takes them: a window of 2 jobs per worker
// queued, each finished job queueing the next from its worker. (Queueing all 16 from this
// thread instead made the baseline wait on it: on a busy machine the woken workers preempt
// it, and it queued a job every ~10 ms.)
void sameWorkTiles(Fixture& f) {
  const ServedTerrain& t = *f.registry.find("demo");
  const TileRequest request = tileRequestFrom(allTiles().lighting(), &t);  // as planStream
  std::vector<v1::LightmapTile> tiles(16);
  std::mutex m;
  std::condition_variable cv;
  int next = 0, left = 16;  // guarded by m
  std::function<void()> queueNext = [&] {  // with m held
    if (next == 16) return;
    f.pool.submit([&, i = next] {
      sameWorkTile(t, f.cache, request, i % 4, i / 4, tiles[i]);
      std::lock_guard lock(m);
      queueNext();
      if (--left == 0) cv.notify_one();
    }, "bench", 1);
    ++next;
  };
  std::unique_lock lock(m);
  for (int w = 0; w < 2 * f.pool.workers(); ++w) queueNext();
  cv.wait(lock, [&] { return left == 0; });
}

// The 16 tiles streamed by the service over loopback; false if any is missing.
bool streamTiles(Fixture& f) {
  int n = 0;
  const grpc::Status s = f.client->streamLightmaps(allTiles(), [&](const v1::LightmapTile&) { ++n; });
  return s.ok() && n == 16;
}

void BM_EngineSameWorkWarm(benchmark::State& state) {
  Fixture& f = fixture();
  f.cache.get(*f.registry.find("demo"), 0, 0, 0);  // warm: the level computed before the clock
  const double cpu0 = processCpuSeconds();
  for (auto _ : state) sameWorkTiles(f);
  cpuPerTile(state, cpu0, 16);
  state.SetItemsProcessed(state.iterations() * 16);
}

void BM_ServiceStreamWarm(benchmark::State& state) {
  Fixture& f = fixture();
  f.cache.get(*f.registry.find("demo"), 0, 0, 0);  // warm, as the baseline
  const double cpu0 = processCpuSeconds();
  for (auto _ : state)
    if (!streamTiles(f)) state.SkipWithError("stream failed");
  cpuPerTile(state, cpu0, 16);
  state.SetItemsProcessed(state.iterations() * 16);
}

// The service's overhead: baseline and service alternately, each iteration both, so that on
// a shared machine both meet the same neighbours. Medians of wall time, and the process's
// CPU time per tile of each (client included on the service's side: they share a process).
void BM_ServiceOverheadWarm(benchmark::State& state) {
  Fixture& f = fixture();
  f.cache.get(*f.registry.find("demo"), 0, 0, 0);
  std::vector<double> engineMs, serviceMs;
  double engineCpu = 0, serviceCpu = 0;
  for (auto _ : state) {
    auto t0 = std::chrono::steady_clock::now();
    double c0 = processCpuSeconds();
    sameWorkTiles(f);
    engineCpu += processCpuSeconds() - c0;
    engineMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    t0 = std::chrono::steady_clock::now();
    c0 = processCpuSeconds();
    if (!streamTiles(f)) state.SkipWithError("stream failed");
    serviceCpu += processCpuSeconds() - c0;
    serviceMs.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  const auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  state.counters["engine_ms"] = median(engineMs);
  state.counters["service_ms"] = median(serviceMs);
  state.counters["wall_overhead_pct"] = 100 * (median(serviceMs) / median(engineMs) - 1);
  state.counters["cpu_overhead_pct"] = 100 * (serviceCpu / engineCpu - 1);
  state.counters["engine_cpu_ms_per_tile"] = engineCpu * 1000 / static_cast<double>(engineMs.size() * 16);
  state.counters["service_cpu_ms_per_tile"] = serviceCpu * 1000 / static_cast<double>(serviceMs.size() * 16);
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
  const double cpu0 = processCpuSeconds();
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    v1::LightmapTile tile;
    f.client->getLightmap(req, tile);
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                     .count());
  }
  cpuPerTile(state, cpu0, 1);
  std::sort(ms.begin(), ms.end());
  state.counters["p50_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
}

BENCHMARK(BM_EngineSameWorkWarm)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);
BENCHMARK(BM_ServiceStreamWarm)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2);
BENCHMARK(BM_ServiceOverheadWarm)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(60);
BENCHMARK(BM_ServiceStreamCold)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(5);
BENCHMARK(BM_GetLightmapWarmLatency)->Unit(benchmark::kMillisecond)->UseRealTime()
    ->Iterations(200);

}  // namespace
}  // namespace terralux::service

BENCHMARK_MAIN();
