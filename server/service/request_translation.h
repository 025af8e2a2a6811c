// The API's requests translated into the engine's terms, once, at the boundary: lighting
// parameters (the sun from a direction or a time and place) and request times.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "engine/lightmap.h"
#include "geo/sun_position.h"
#include "geo/void_fill.h"
#include "service/served_terrain.h"
#include "service/tile_request.h"
#include "terralux/v1/terralux.pb.h"

namespace terralux::service {

// The engine's lighting parameters from the API's, with defaults filled in and the sun from
// lighting.time at the terrain's centre when given; throws InvalidInput naming the bad field.
LightingParams lightingFromRequest(const v1::LightingParameters& request,
                                   const ServedTerrain* terrain = nullptr);

// The tile request (lighting, quality, output) of the API's lighting; throws InvalidInput
// naming the bad field. Its lighting's sun is the request's true sun until jobs are made.
TileRequest tileRequestFrom(const v1::LightingParameters& request,
                            const ServedTerrain* terrain = nullptr);

// The fill a request's void_fill asks for (defaults filled in), none for NONE or unset;
// throws InvalidInput naming `field` and the bad member.
std::optional<geo::VoidFill> voidFillFrom(const std::string& field, const v1::VoidFill& r);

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
