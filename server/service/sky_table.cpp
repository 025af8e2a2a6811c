#include "service/sky_table.h"

#include <cmath>

#include "engine/sky.h"
#include "engine/sun.h"
#include "service/request_log.h"
#include "service/request_translation.h"
#include "service/rpc_status.h"

namespace terralux::service {

namespace {

// The sun (true degrees) and time of each state of the series the request asks for.
struct StateSun {
  double azimuthDeg, elevationDeg;
  std::string time;
};

std::vector<StateSun> series(const ServedTerrain& terrain, const v1::GetSkyTableRequest& r,
                             const LightingParams& first) {
  const v1::LightingParameters& l = r.lighting();
  if (!r.time_end().empty() && l.time().empty()) throw InvalidInput("time_end needs lighting.time");
  if (r.steps() > 0 && l.time().empty() && !std::isfinite(r.azimuth_end_deg()))
    throw InvalidInput("azimuth_end_deg must be finite");
  double t0 = 0, t1 = 0;
  if (!l.time().empty()) {
    t0 = parseRequestTime("lighting.time", l.time()).unix_seconds;
    t1 = r.time_end().empty() ? t0 : parseRequestTime("time_end", r.time_end()).unix_seconds;
    if (t1 < t0) throw InvalidInput("time_end is before lighting.time");
  }
  std::vector<StateSun> out;
  const double a0 = degrees(first.sun_azimuth);
  for (int step = 0; step <= r.steps(); ++step) {
    const double f = r.steps() == 0 ? 0.0 : static_cast<double>(step) / r.steps();
    if (l.time().empty()) {
      const double az = r.steps() == 0 ? a0 : a0 + (r.azimuth_end_deg() - a0) * f;
      out.push_back({std::fmod(std::fmod(az, 360) + 360, 360), degrees(first.sun_elevation), ""});
    } else {
      const std::string when = geo::formatIso8601({t0 + f * (t1 - t0)});
      const SunDirectionDeg sun = sunFor(&terrain, l, when);
      out.push_back({sun.azimuth, sun.elevation, when});
    }
  }
  return out;
}

// The sky table at `entries` equally spaced effective horizons, resampled linearly from the
// engine's own table (which the server's lightmaps read).
void fillSectors(const SkySectorTable& table, int entries, v1::SkyState& state) {
  const int d = table.directions();
  state.mutable_sectors()->Resize(d * entries * 6, 0.0f);
  float* out = state.mutable_sectors()->mutable_data();
  constexpr int last = SkySectorTable::kEntries - 1;
  for (int k = 0; k < d; ++k)
    for (int j = 0; j < entries; ++j) {
      const double u = static_cast<double>(j) * last / (entries - 1);
      const int j0 = std::min(static_cast<int>(u), last - 1);
      const float t = static_cast<float>(u - j0);
      const auto& a = table.entry(k, j0);
      const auto& b = table.entry(k, j0 + 1);
      for (int c = 0; c < 6; ++c) out[(k * entries + j) * 6 + c] = a[c] + t * (b[c] - a[c]);
    }
}

}  // namespace

grpc::Status checkSkyTable(const TerrainRegistry& terrains, int maxSteps, std::size_t maxBytes,
                           const v1::GetSkyTableRequest& request, std::size_t* replyBytes) {
  const ServedTerrain* terrain = terrains.find(request.terrain());
  if (!terrain) return unknownTerrain(terrains, request.terrain());
  const long entries = request.entries() == 0 ? 65 : request.entries();
  if (entries < 2 || entries > SkySectorTable::kEntries)
    return invalid("entries must be in [2, 1024] (0: 65)");
  if (request.steps() < 0) return invalid("steps must be >= 0");
  if (request.steps() > maxSteps)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED, "steps " + std::to_string(request.steps()) +
                                                      " over the limit of " +
                                                      std::to_string(maxSteps)};
  const long states = static_cast<long>(request.steps()) + 1, d = terrain->directions();
  if (states * d > kMaxSkySectorTables)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            std::to_string(states) + " states of " + std::to_string(d) +
                " directions are " + std::to_string(states * d) +
                " sector tables, over the limit of " + std::to_string(kMaxSkySectorTables) +
                " a call; ask for fewer steps"};
  // Each state: its sectors (packed floats) and a few scalars; the table: a header.
  const std::size_t bytes =
      static_cast<std::size_t>(states) * (static_cast<std::size_t>(d) * entries * 6 * 4 + 96) + 256;
  if (bytes > maxBytes)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "the reply would be about " + std::to_string(bytes) +
                " bytes, over the message limit of " + std::to_string(maxBytes) +
                "; ask for fewer steps or entries"};
  if (replyBytes) *replyBytes = bytes;
  return grpc::Status::OK;
}

grpc::Status fillSkyTable(const TerrainRegistry& terrains, int maxSteps, std::size_t maxBytes,
                          const v1::GetSkyTableRequest& request, v1::SkyTable* out) {
  if (grpc::Status s = checkSkyTable(terrains, maxSteps, maxBytes, request, nullptr); !s.ok())
    return s;
  const ServedTerrain* terrain = terrains.find(request.terrain());
  const int entries = request.entries() == 0 ? 65 : request.entries();
  LightingParams params;
  std::vector<StateSun> suns;
  try {
    params = lightingFromRequest(request.lighting(), terrain);
    suns = series(*terrain, request, params);
  } catch (const InvalidInput& e) {
    return invalid(e.what());
  }
  const int d = terrain->directions();
  out->set_directions(d);
  out->set_entries(entries);
  out->set_convergence_deg(terrain->convergenceDeg());
  out->set_sun_radius_deg(degrees(params.sun_radius));
  for (int c = 0; c < 3; ++c) out->add_albedo(params.albedo[c]);
  switch (params.interreflection) {
    case InterreflectionMode::kNone: out->set_interreflection(v1::INTERREFLECTION_NONE); break;
    case InterreflectionMode::kLocal: out->set_interreflection(v1::INTERREFLECTION_LOCAL); break;
    case InterreflectionMode::kNeighbourhood:
      out->set_interreflection(v1::INTERREFLECTION_NEIGHBOURHOOD);
      break;
  }
  out->set_interreflection_radius(params.interreflection_radius);
  for (std::size_t i = 0; i < suns.size(); ++i) {
    v1::SkyState& s = *out->add_states();
    s.set_step(static_cast<int>(i));
    s.set_time(suns[i].time);
    s.set_sun_azimuth_deg(suns[i].azimuthDeg);
    s.set_sun_elevation_deg(suns[i].elevationDeg);
    // As the server relights (computeTile): the sky in the grid's frame, whose north is off
    // true north by the meridian convergence.
    SkyParams sky = params.sky_params;
    sky.sun_azimuth = radians(suns[i].azimuthDeg - terrain->convergenceDeg());
    sky.sun_elevation = radians(suns[i].elevationDeg);
    const Rgb dni = params.sun ? directNormalIrradiance(sky.sun_elevation, sky.turbidity) : Rgb{};
    for (int c = 0; c < 3; ++c) s.add_direct_normal_irradiance(dni[c]);
    // Sectors centred on the horizons' directions: k 360 / D true, so grid less convergence.
    if (params.sky)
      fillSectors(SkySectorTable(Sky(sky), d, nullptr, -radians(terrain->convergenceDeg())), entries, s);
  }
  const std::size_t bytes = out->ByteSizeLong();
  if (bytes > maxBytes)
    return {grpc::StatusCode::RESOURCE_EXHAUSTED,
            "the reply would be " + std::to_string(bytes) + " bytes, over the message limit of " +
                std::to_string(maxBytes) + "; ask for fewer steps or entries"};
  return grpc::Status::OK;
}

}  // namespace terralux::service
