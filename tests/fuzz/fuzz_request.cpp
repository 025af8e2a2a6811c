// libFuzzer target: any bytes as a request's lighting parameters, against the validation
// every request goes through. A bad value must end as InvalidInput (INVALID_ARGUMENT for the
// client), never a crash, a hang or undefined behaviour.
#include <cstddef>
#include <cstdint>

#include "engine/errors.h"
#include "engine/terrain_generator.h"
#include "service/tile_service.h"

using namespace terralux;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const auto terrain = [] {
    TerrainSpec spec;
    spec.width = spec.height = 33;
    service::TerrainOptions o;
    o.tile_size = 16;
    return service::makeDemoTerrain("demo", spec, o);
  }();
  v1::LightingParameters request;
  if (!request.ParseFromArray(data, static_cast<int>(size))) return 0;
  try {
    const LightingParams p = service::lightingFromRequest(request, terrain.get());
    p.validate();
  } catch (const InvalidInput&) {
  }
  return 0;
}
