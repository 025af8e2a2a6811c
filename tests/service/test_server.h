// An in-process terralux server for the service tests: a real gRPC server on a loopback
// port picked by the OS.
#pragma once

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "engine/lightmap.h"
#include "engine/terrain_generator.h"
#include "service/tile_service.h"
#include "service/unparseable_requests.h"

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
  // `otherClient`: also listen on [::1], where a client is another client than on 127.0.0.1
  // (the service tells clients apart by peer address without the port).
  explicit TestServer(int workers = 2, ServiceLimits limits = {}, DiskCache* disk = nullptr,
                      std::unique_ptr<ServedTerrain> terrain = testTerrain(),
                      RequestLog::Sink log = {}, std::size_t queue = 64, bool otherClient = false,
                      std::string_view horizonMethod = "sweep")
      : compute(2), cache(256u << 20, compute, disk, horizonMethod), pool(workers, queue),
        service(registry, cache, pool, limits, std::move(log)) {
    registry.add(std::move(terrain));
    grpc::ServerBuilder builder;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(), &port);
    if (otherClient)
      builder.AddListeningPort("[::1]:0", grpc::InsecureServerCredentials(), &otherPort);
    builder.RegisterService(&service);
    std::vector<std::unique_ptr<grpc::experimental::ServerInterceptorFactoryInterface>> creators;
    creators.push_back(unparseableRequests(service.requestLog()));
    builder.experimental().SetInterceptorCreators(std::move(creators));
    server = builder.BuildAndStart();
  }
  ~TestServer() {
    server->Shutdown(std::chrono::system_clock::now() + std::chrono::seconds(2));
    pool.shutdown();
  }
  std::string target() const { return "127.0.0.1:" + std::to_string(port); }
  std::string otherTarget() const { return "[::1]:" + std::to_string(otherPort); }
  const ServedTerrain& terrain() const { return *registry.find("demo"); }

  TerrainRegistry registry;
  ThreadPool compute;
  GeometryCache cache;
  WorkerPool pool;
  TileService service;
  std::unique_ptr<grpc::Server> server;
  int port = 0, otherPort = 0;
};

// The engine's side of the service tests, from its public API only (never the service's own
// request mapping): expected tiles are what the engine computes with parameters built here.

// A request's lighting that gives only the sun (degrees), as float RGB.
inline v1::LightingParameters lighting(double az = 135, double el = 30) {
  v1::LightingParameters l;
  l.mutable_sun()->set_azimuth_deg(az);
  l.mutable_sun()->set_elevation_deg(el);
  l.set_encoding(v1::ENCODING_RGB_FLOAT);
  return l;
}

// The engine's lighting for a request that sets only the sun (degrees) and leaves every other
// field at the default the proto documents: clear sky of turbidity 3, neighbourhood
// interreflection, albedo 0.2, the real sun's radius of 0.2666 degrees, sun, sky and shadows on.
inline LightingParams protoDefaultLighting(double sunAzimuthDeg, double sunElevationDeg) {
  LightingParams p;
  p.sun_azimuth = radians(sunAzimuthDeg);
  p.sun_elevation = radians(sunElevationDeg);
  p.sun_radius = radians(0.2666);
  p.sun = p.sky = p.shadows = true;
  p.sky_params.model = SkyModelKind::kClear;
  p.sky_params.turbidity = 3;
  p.interreflection = InterreflectionMode::kNeighbourhood;
  p.albedo = {0.2f, 0.2f, 0.2f};
  p.normal_table = false;
  return p;
}

// A whole level's lighting geometry from the engine's sweep, or another method (what an
// in-memory terrain's level is served from: a synthetic terrain, so no curvature).
inline LightingGeometry levelGeometry(const Heightfield& f, int directions = 16,
                                      std::string_view method = "sweep") {
  InlineExecutor ex;
  HorizonOptions o;
  o.directions = directions;
  return LightingGeometry(f, makeHorizonMethod(method)->compute(f, o, ex), ex);
}

// The samples of `w` out of a lit level, row-major.
inline std::vector<Rgb> cut(const std::vector<Rgb>& level, int levelWidth, const Window& w) {
  std::vector<Rgb> out;
  for (int r = w.y0; r < w.y0 + w.h; ++r)
    for (int c = w.x0; c < w.x0 + w.w; ++c)
      out.push_back(level[static_cast<std::size_t>(r) * levelWidth + c]);
  return out;
}

// A window of a level as the engine lights it on its own (relit with an apron of the
// interreflection radius, as far as the level reaches, the interreflection bounded over the
// window's texels), from the engine's public API.
inline std::vector<Rgb> engineWindow(const LightingGeometry& level, const Window& w,
                                     LightingParams p) {
  const int apron =
      p.interreflection == InterreflectionMode::kNeighbourhood ? p.interreflection_radius : 0;
  const int x0 = std::max(0, w.x0 - apron), y0 = std::max(0, w.y0 - apron);
  const int x1 = std::min(level.width, w.x0 + w.w + apron);
  const int y1 = std::min(level.height, w.y0 + w.h + apron);
  const LightingGeometry part = level.window(x0, y0, x1 - x0, y1 - y0);
  p.interreflection_texels = {w.x0 - x0, w.y0 - y0, w.x0 - x0 + w.w, w.y0 - y0 + w.h};
  InlineExecutor ex;
  return cut(relight(part, p, ex).irradiance, part.width, {w.x0 - x0, w.y0 - y0, w.w, w.h});
}

// Largest relative difference between two linear RGB tiles (floats, 3 per sample), with
// values under `floor` compared as if they were `floor` (dark texels).
inline double worstRelative(const std::vector<float>& a, const std::vector<float>& b,
                            double floor = 1e-3) {
  if (a.size() != b.size()) return INFINITY;
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    worst = std::max(worst, std::fabs(a[i] - b[i]) / std::max<double>(std::fabs(a[i]), floor));
  return worst;
}

// IEEE 754 binary16 to float, by its definition: 1 sign bit, 5 exponent bits (bias 15),
// 10 fraction bits; exponent 0 is subnormal (2^-14 * m / 1024).
inline float fromHalf(std::uint16_t bits) {
  const int exponent = (bits >> 10) & 31, fraction = bits & 1023;
  const float sign = bits & 0x8000 ? -1.0f : 1.0f;
  if (exponent == 31) return fraction ? NAN : sign * INFINITY;
  if (exponent == 0) return sign * std::ldexp(static_cast<float>(fraction), -24);
  return sign * std::ldexp(1.0f + fraction / 1024.0f, exponent - 15);
}

inline std::vector<float> floats(const std::vector<Rgb>& v) {
  std::vector<float> out;
  for (const Rgb& x : v) out.insert(out.end(), {x.r, x.g, x.b});
  return out;
}

}  // namespace terralux::service
