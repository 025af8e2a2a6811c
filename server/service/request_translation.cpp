#include "service/request_translation.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "engine/errors.h"
#include "engine/math.h"

namespace terralux::service {

namespace {

// Where the sun is seen from for a time: the terrain's centre, or the request's place on a
// terrain without a CRS.
geo::Observer observerFor(const ServedTerrain& terrain, const v1::LightingParameters& r) {
  geo::Observer o;
  const auto centre = geo::centreLatLon(terrain.georef(), terrain.shape(0).width,
                                        terrain.shape(0).height);
  if (centre) {
    o.latitude_deg = centre->first;
    o.longitude_deg = centre->second;
  } else if (r.latitude_deg() != 0 || r.longitude_deg() != 0) {
    o.latitude_deg = r.latitude_deg();
    o.longitude_deg = r.longitude_deg();
  } else {
    throw InvalidInput("lighting.time on terrain '" + terrain.name() +
                       (terrain.georef().hasCrs()
                            ? "', whose CRS gives no latitude and longitude for its centre"
                            : "', which has no CRS") +
                       ": give latitude_deg and longitude_deg too");
  }
  o.height_m = 0.5 * (terrain.minHeight() + terrain.maxHeight());
  return o;
}

}  // namespace

geo::UtcTime parseRequestTime(const std::string& field, const std::string& text) {
  try {
    return geo::parseIso8601(text);
  } catch (const std::invalid_argument& e) {
    throw InvalidInput(field + ": " + e.what());
  }
}

SunDirectionDeg sunFor(const ServedTerrain* terrain, const v1::LightingParameters& r,
                       const std::string& time) {
  if (!time.empty()) {
    if (!terrain) throw InvalidInput("lighting.time needs a terrain");
    geo::SunPosition p;
    try {
      p = geo::sunPosition(parseRequestTime("lighting.time", time), observerFor(*terrain, r));
    } catch (const std::invalid_argument& e) {
      throw InvalidInput(std::string("lighting: ") + e.what());
    }
    return {p.azimuth_deg, p.elevation_deg};
  }
  if (!r.has_sun()) throw InvalidInput("lighting.sun or lighting.time is required");
  return {r.sun().azimuth_deg(), r.sun().elevation_deg()};
}

LightingParams lightingFromRequest(const v1::LightingParameters& r, const ServedTerrain* terrain) {
  LightingParams p;
  if (r.has_sun() && !r.time().empty())
    throw InvalidInput("lighting: give sun or time, not both");
  if (!(r.horizon_tolerance_deg() >= 0 && r.horizon_tolerance_deg() <= 45))
    throw InvalidInput("lighting.horizon_tolerance_deg must be in [0, 45] (0: fixed directions)");
  const SunDirectionDeg sun = sunFor(terrain, r, r.time());
  if (!std::isfinite(sun.azimuth)) throw InvalidInput("lighting.sun.azimuth_deg must be finite");
  p.sun_azimuth = radians(sun.azimuth);
  p.sun_elevation = radians(sun.elevation);
  p.sun = !r.disable_sun();
  p.sky = !r.disable_sky();
  p.shadows = !r.disable_shadows();
  switch (r.sky()) {
    case v1::SKY_MODEL_UNIFORM: p.sky_params.model = SkyModelKind::kUniform; break;
    case v1::SKY_MODEL_OVERCAST: p.sky_params.model = SkyModelKind::kOvercast; break;
    case v1::SKY_MODEL_UNSPECIFIED:
    case v1::SKY_MODEL_CLEAR: p.sky_params.model = SkyModelKind::kClear; break;
    default: throw InvalidInput("lighting.sky: unknown sky model " + std::to_string(r.sky()));
  }
  if (r.turbidity() != 0) p.sky_params.turbidity = r.turbidity();
  if (r.sky_radiance() != 0) {
    if (!(r.sky_radiance() > 0)) throw InvalidInput("lighting.sky_radiance must be > 0");
    const float l = static_cast<float>(r.sky_radiance());
    p.sky_params.uniform_radiance = {l, l, l};
    p.sky_params.overcast_zenith_radiance = l;
  }
  switch (r.interreflection()) {
    case v1::INTERREFLECTION_NONE: p.interreflection = InterreflectionMode::kNone; break;
    case v1::INTERREFLECTION_LOCAL: p.interreflection = InterreflectionMode::kLocal; break;
    case v1::INTERREFLECTION_UNSPECIFIED:
    case v1::INTERREFLECTION_NEIGHBOURHOOD:
      p.interreflection = InterreflectionMode::kNeighbourhood;
      break;
    default: throw InvalidInput("lighting.interreflection: unknown form");
  }
  if (r.albedo_size() == 1) {
    p.albedo = {r.albedo(0), r.albedo(0), r.albedo(0)};
  } else if (r.albedo_size() == 3) {
    p.albedo = {r.albedo(0), r.albedo(1), r.albedo(2)};
  } else if (r.albedo_size() != 0) {
    throw InvalidInput("lighting.albedo takes 1 or 3 values");
  }
  if (r.sun_radius_deg() != 0) p.sun_radius = radians(r.sun_radius_deg());
  p.normal_table = r.normal_table();
  if (!(r.interreflection_tolerance() >= 0 && r.interreflection_tolerance() < 1))
    throw InvalidInput("lighting.interreflection_tolerance must be in [0, 1) (0: always)");
  p.interreflection_tolerance = r.interreflection_tolerance();
  if (!v1::SunHorizon_IsValid(r.sun_horizon()))
    throw InvalidInput("lighting.sun_horizon: unknown value " + std::to_string(r.sun_horizon()));
  if (!v1::Encoding_IsValid(r.encoding()))
    throw InvalidInput("lighting.encoding: unknown encoding " + std::to_string(r.encoding()));
  if (r.exposure() < 0 || !std::isfinite(r.exposure()))
    throw InvalidInput("lighting.exposure must be finite and >= 0");
  p.validate();
  return p;
}

TileRequest tileRequestFrom(const v1::LightingParameters& r, const ServedTerrain* terrain) {
  TileRequest out;
  out.lighting = lightingFromRequest(r, terrain);  // validates every field
  if (r.horizon_tolerance_deg() > 0) out.horizon_tolerance_deg = r.horizon_tolerance_deg();
  switch (r.encoding()) {
    case v1::ENCODING_SRGB8: out.encoding = TileEncoding::kSrgb8; break;
    case v1::ENCODING_EXR: out.encoding = TileEncoding::kExr; break;
    case v1::ENCODING_RGB_FLOAT: out.encoding = TileEncoding::kRgbFloat; break;
    default: out.encoding = TileEncoding::kRgbHalf; break;  // UNSPECIFIED, RGB_HALF
  }
  if (r.exposure() > 0) out.exposure = r.exposure();
  out.quantity = r.radiance() ? TileQuantity::kRadiance : TileQuantity::kIrradiance;
  out.sun_own_horizon = r.sun_horizon() != v1::SUN_HORIZON_INTERPOLATED;
  out.void_fill = voidFillFrom("lighting.void_fill", r.void_fill());
  return out;
}

std::optional<geo::VoidFill> voidFillFrom(const std::string& field, const v1::VoidFill& r) {
  if (!v1::VoidFillMode_IsValid(r.mode()))
    throw InvalidInput(field + ".mode: unknown value " + std::to_string(r.mode()));
  if (r.mode() != v1::VOID_FILL_INTERPOLATE) {
    if (r.max_distance() != 0 || r.smoothing_iterations() != 0)
      throw InvalidInput(field + ": max_distance and smoothing_iterations need mode "
                         "VOID_FILL_INTERPOLATE");
    return std::nullopt;
  }
  geo::VoidFill f;
  if (r.max_distance() != 0) f.max_distance = r.max_distance();
  f.smoothing_iterations = r.smoothing_iterations();
  try {
    geo::validate(f);
  } catch (const InvalidInput& e) {
    // "void fill: max_distance ..." as "lighting.void_fill.max_distance ..."
    std::string what = e.what();
    const std::string prefix = "void fill: ";
    if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
    throw InvalidInput(field + "." + what);
  }
  return f;
}

TileJob jobFor(const ServedTerrain& terrain, const TileRef& tile, int step, double azimuthDeg,
               double elevationDeg, std::string time) {
  TileJob j;
  j.tile = tile;
  j.step = step;
  // Requests and replies give true azimuths; horizons run along the grid, whose north is off
  // true north by the meridian convergence on projected rasters.
  j.grid_azimuth = radians(azimuthDeg - terrain.convergenceDeg());
  j.elevation = radians(elevationDeg);
  j.azimuth_deg = azimuthDeg;
  j.elevation_deg = degrees(j.elevation);
  j.time = std::move(time);
  return j;
}

}  // namespace terralux::service
