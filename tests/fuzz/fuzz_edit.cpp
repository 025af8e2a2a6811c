// libFuzzer target: any bytes as a DeformTerrainRequest, through the service's handler on a
// small in-memory terrain. Every input must end as OK or a clear refusal (INVALID_ARGUMENT,
// RESOURCE_EXHAUSTED, FAILED_PRECONDITION, NOT_FOUND), never a crash or undefined behaviour,
// and an accepted edit must leave every height finite or void.
#include <grpcpp/grpcpp.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>

#include "engine/terrain_generator.h"
#include "service/tile_service.h"

using namespace terralux;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static ThreadPool compute(1);
  static service::WorkerPool workers(1, 4);
  v1::DeformTerrainRequest request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  if (request.terrain().empty()) request.set_terrain("demo");  // reach the edit itself
  TerrainSpec spec;
  spec.width = spec.height = 33;
  service::TerrainOptions o;
  o.tile_size = 16;
  service::TerrainRegistry registry;
  registry.add(service::makeDemoTerrain("demo", spec, o));
  service::GeometryCache cache(8u << 20, compute);
  service::ServiceLimits limits;
  limits.max_edit_samples = 4096;
  limits.open_mutations = true;  // reach the edit itself
  service::TileService service(registry, cache, workers, limits);
  grpc::ServerContext context;
  v1::TerrainChange change;
  const grpc::Status s = service.deform(context, request, &change);
  switch (s.error_code()) {
    case grpc::StatusCode::OK: {
      const Heightfield& f = registry.find("demo")->heldLevel(0);
      for (std::size_t i = 0; i < f.size(); ++i)
        if (!std::isfinite(f.heights()[i])) std::abort();  // voids are filled, never NaN
      if (change.version() != 2) std::abort();
      break;
    }
    case grpc::StatusCode::INVALID_ARGUMENT:
    case grpc::StatusCode::RESOURCE_EXHAUSTED:
    case grpc::StatusCode::FAILED_PRECONDITION:
    case grpc::StatusCode::NOT_FOUND:
      break;
    default:
      std::abort();
  }
  return 0;
}
