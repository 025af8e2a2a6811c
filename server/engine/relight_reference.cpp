#include "engine/relight_reference.h"

#include <cmath>
#include <limits>
#include <optional>

#include "engine/direct_light.h"  // startLightmap
#include "engine/interreflection.h"

namespace terralux {

void relightReference(const LightingGeometry& g, const LightingParams& p, Executor& executor,
                      Lightmap& out) {
  startLightmap(g, p, out);
  const std::size_t n = g.texels();

  // The sun as before, from sunVisibleFraction at every texel (not DirectLight's shortcut).
  const Rgb dni = p.sun ? directNormalIrradiance(p.sun_elevation, p.sky_params.turbidity) : Rgb{};
  const Vec3 sun = directionFromAngles(p.sun_azimuth, p.sun_elevation);
  const NormalTable normalTable;
  const std::vector<float> visible =
      p.sun && p.shadows
          ? sunVisibility(g, p.sun_azimuth, p.sun_elevation, p.sun_radius, executor,
                          p.sun_horizon)
          : std::vector<float>(n, 1.0f);
  SkyParams skyParams = p.sky_params;
  skyParams.sun_azimuth = p.sun_azimuth;
  skyParams.sun_elevation = p.sun_elevation;
  std::optional<SkySectorTable> skyTable;
  if (p.sky) skyTable.emplace(Sky(skyParams), g.directions, &executor, g.horizons.azimuth(0));
  const float nan = std::numeric_limits<float>::quiet_NaN();

  executor.parallelFor(n, [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      if (g.voids[i]) {
        out.irradiance[i] = {nan, nan, nan};
        continue;
      }
      Rgb e;
      const float cosine = std::max(
          0.0f, dot(p.normal_table ? normalTable.normal(g.normalIndex[i]) : g.normals[i], sun));
      if (p.sun && cosine > 0) e += dni * (cosine * visible[i]);
      if (skyTable)
        e += skyTable->irradiance(g.normals[i], g.skyIndex.data() + i * g.directions);
      out.irradiance[i] = e;
    }
  });

  addInterreflectionPasses(g, p, executor, out);
}

void addInterreflectionPasses(const LightingGeometry& g, const LightingParams& p,
                              Executor& executor, Lightmap& out) {
  out.interreflection_bound = 0;
  out.interreflection_skipped = false;
  if (p.interreflection_tolerance > 0 && p.interreflection != InterreflectionMode::kNone) {
    out.interreflection_bound =
        interreflectionBound(g, p.interreflection, p.albedo, out.irradiance,
                             p.interreflection_texels, executor);
    out.interreflection_skipped = out.interreflection_bound <= p.interreflection_tolerance;
  }
  if (!out.interreflection_skipped)
    addInterreflection(g, p.interreflection, p.interreflection_radius, p.albedo,
                       out.irradiance, out.scratch, executor);
}

}  // namespace terralux
