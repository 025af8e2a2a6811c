#include "engine/relight_reference.h"

#include <cmath>
#include <limits>
#include <optional>

#include "engine/direct_light.h"
#include "engine/interreflection.h"

namespace terralux {

void relightReference(const LightingGeometry& g, const LightingParams& p, Executor& executor,
                      Lightmap& out) {
  startLightmap(g, p, out);
  const std::size_t n = g.texels();

  const DirectLight direct(g, p, executor);  // for its sun, the same as before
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
      Rgb e = direct.sun(i);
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
