// A lightmap request in the server's own terms, made once from the API's at the boundary
// (request_translation.h). The scheduler, the cache and computeTile read this, never a proto
// message: units are settled (radians, the sun's azimuth from the grid's north) and what a
// zero or a missing field meant is said by the types.
#pragma once

#include <optional>
#include <string>

#include "engine/lightmap.h"
#include "geo/void_fill.h"
#include "service/served_terrain.h"
#include "terralux/v1/defaults.h"

namespace terralux::service {

enum class TileEncoding { kRgbHalf, kRgbFloat, kSrgb8, kExr };
enum class TileQuantity { kIrradiance, kRadiance };  // radiance: albedo / pi * E

// What every tile of a request shares.
struct TileRequest {
  // The lighting, defaults filled in; its sun is each job's (TileJob).
  LightingParams lighting;
  // Adaptive quality: each tile planned for horizons within this mean error (degrees);
  // none: the terrain's fixed directions.
  std::optional<double> horizon_tolerance_deg;
  TileEncoding encoding = TileEncoding::kRgbHalf;
  double exposure = v1::kDefaultExposure;  // for kSrgb8, > 0
  TileQuantity quantity = TileQuantity::kIrradiance;
  // Each tile's sun horizon swept at the sun's own azimuth (LightingParams::sun_horizon);
  // false: interpolated between the terrain's directions.
  bool sun_own_horizon = true;
  // Voids lit as ground filled this way (the filled terrain's tiles); none: NaN at voids.
  std::optional<geo::VoidFill> void_fill;
};

// One tile of a request at one sun position.
struct TileJob {
  TileRef tile;
  int step = 0;
  // The sun (radians) as the horizons see it: azimuth from the grid's north (the true
  // azimuth less the meridian convergence), elevation.
  double grid_azimuth = 0, elevation = 0;
  // The sun as the reply gives it back: true azimuth and elevation (degrees).
  double azimuth_deg = 0, elevation_deg = 0;
  std::string time;  // UTC, when the request gave times
};

// A job for `tile` with the sun at true (azimuthDeg, elevationDeg) over `terrain`.
TileJob jobFor(const ServedTerrain& terrain, const TileRef& tile, int step, double azimuthDeg,
               double elevationDeg, std::string time);

}  // namespace terralux::service
