#include "service/tile_compute.h"

#include <chrono>
#include <cmath>
#include <span>

#include "engine/window_lighting.h"
#include "service/rpc_status.h"
#include "service/tile_encoding.h"

namespace terralux::service {

namespace {

// Every value of `window` finite except on voids (which are NaN by design), or NonFiniteResult.
void requireFinite(std::span<const Rgb> values, const LightingGeometry& g, const Window& window) {
  for (int r = 0; r < window.h; ++r)
    for (int c = 0; c < window.w; ++c) {
      const Rgb& v = values[static_cast<std::size_t>(r) * window.w + c];
      const std::size_t i = static_cast<std::size_t>(window.y0 + r) * g.width + window.x0 + c;
      if (!g.voids[i] && !(std::isfinite(v.r) && std::isfinite(v.g) && std::isfinite(v.b)))
        throw NonFiniteResult(
            "the lightmap has non-finite values: the terrain's heights are out of range here");
    }
}

}  // namespace

void computeTile(const ServedTerrain& terrain, GeometryCache& cache, const TileRequest& request,
                 const TileJob& job, const std::string& replica, v1::LightmapTile& out) {
  const TileRef& t = job.tile;
  // Adaptive quality: the tile's own plan picks its geometry; else the terrain's.
  const std::optional<double> tolerance = request.horizon_tolerance_deg;
  TilePlan plan;
  plan.directions = terrain.directions();
  HorizonWork work = TerrainDirections{};
  if (tolerance) {
    plan = cache.plan(terrain, t.level, t.x, t.y, *tolerance);
    if (plan.horizons)
      work = PlannedDirections{plan.directions, plan.far_field};
    else
      work = FlatTile{};
  }
  const GeometryCache::Result g = cache.get(terrain, t.level, t.x, t.y, work);
  LightingParams params = request.lighting;
  params.sun_azimuth = job.grid_azimuth;
  params.sun_elevation = job.elevation;
  const auto t1 = Clock::now();
  const Window w = terrain.tileWindow(t.level, t.x, t.y);
  const Window local{w.x0 - g.x0, w.y0 - g.y0, w.w, w.h};
  // The sun's own horizon over the geometry's texels (the level's in memory, shared by the
  // level's tiles at this sun position; the tile's windowed).
  std::shared_ptr<const std::vector<float>> ownSun;
  if (request.sun_own_horizon)
    ownSun = cache.sunHorizon(terrain, t.level, t.x, t.y, work, g.version, job.grid_azimuth);
  if (ownSun) params.sun_horizon = *ownSun;
  const Lightmap lit = relightWindow(
      *g.geometry, {local.x0, local.y0, local.x0 + local.w, local.y0 + local.h}, params);
  const std::vector<Rgb> values =
      request.quantity == TileQuantity::kRadiance ? lit.radiance() : lit.irradiance;
  requireFinite(values, *g.geometry, local);
  out.mutable_tile()->set_level(t.level);
  out.mutable_tile()->set_x(t.x);
  out.mutable_tile()->set_y(t.y);
  out.set_width(w.w);
  out.set_height(w.h);
  encodeTile(values, w.w, w.h, request.encoding, request.exposure, out);
  out.set_sun_azimuth_deg(job.azimuth_deg);
  out.set_sun_elevation_deg(job.elevation_deg);
  out.set_step(job.step);
  out.set_time(job.time);
  out.set_terrain_version(g.version);
  out.mutable_stats()->set_horizon_cache_hit(g.hit);
  out.mutable_stats()->set_horizon_seconds(g.hit ? 0 : g.seconds);
  out.mutable_stats()->set_relight_seconds(since(t1));
  out.mutable_stats()->set_replica(replica);
  v1::TileQuality& quality = *out.mutable_quality();
  quality.set_adaptive(tolerance.has_value());
  quality.set_directions(plan.horizons ? plan.directions : 0);
  quality.set_horizons_skipped(!plan.horizons);
  quality.set_estimate_deg(tolerance ? plan.estimate_deg : 0);
  quality.set_far_field_skipped(tolerance && plan.horizons && !plan.far_field);
  quality.set_tolerance_clamped_deg(tolerance ? plan.clamped_deg : 0);
  quality.set_sun_own_horizon(ownSun != nullptr);
  quality.set_interreflection_skipped(lit.interreflection_skipped);
  quality.set_interreflection_bound(lit.interreflection_bound);
}

}  // namespace terralux::service
