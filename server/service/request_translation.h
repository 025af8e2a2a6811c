// The API's requests translated into the engine's terms, once, at the boundary: lighting
// parameters (the sun from a direction or a time and place), request times, and a tile's
// window relit exactly as the engine lights the whole geometry.
#pragma once

#include <string>
#include <vector>

#include "engine/lightmap.h"
#include "geo/sun_position.h"
#include "service/terrain_registry.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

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

// A request's time (ISO 8601 with an offset); throws InvalidInput naming `field`.
geo::UtcTime parseRequestTime(const std::string& field, const std::string& text);

// The sun (degrees, azimuth from true north) a lighting request asks for at `time` (the
// request's own sun when `time` is empty); throws InvalidInput naming the bad field.
struct SunDirectionDeg {
  double azimuth, elevation;
};
SunDirectionDeg sunFor(const ServedTerrain* terrain, const v1::LightingParameters& r,
                       const std::string& time);

}  // namespace terralux::service
