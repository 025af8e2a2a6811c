#include "engine/lightmap.h"

#include <cmath>
#include <limits>

#include "engine/direct_light.h"
#include "engine/interreflection.h"
#include "engine/relight_reference.h"

namespace terralux {

InterreflectionMode interreflectionFromName(std::string_view name) {
  if (name == "none") return InterreflectionMode::kNone;
  if (name == "neighbourhood" || name == "neighborhood") return InterreflectionMode::kNeighbourhood;
  if (name == "local") return InterreflectionMode::kLocal;
  throw InvalidInput("unknown interreflection form '" + std::string(name) +
                     "' (known: none, neighbourhood, local)");
}

std::string_view interreflectionName(InterreflectionMode mode) {
  switch (mode) {
    case InterreflectionMode::kNone: return "none";
    case InterreflectionMode::kNeighbourhood: return "neighbourhood";
    case InterreflectionMode::kLocal: return "local";
  }
  return "?";
}

void LightingParams::validate() const {
  if (!std::isfinite(sun_azimuth))
    throw InvalidInput("lighting: sun azimuth must be finite");
  if (!(sun_elevation >= -kHalfPi && sun_elevation <= kHalfPi))
    throw InvalidInput("lighting: sun elevation must be in [-90, 90] degrees");
  if (!(sun_radius > 0 && sun_radius < radians(45)))
    throw InvalidInput("lighting: sun disc radius must be in (0, 45) degrees");
  for (int c = 0; c < 3; ++c)
    if (!(albedo[c] >= 0 && albedo[c] < 1))
      throw InvalidInput("lighting: albedo must be in [0, 1) per channel");
  if (interreflection_radius < 1)
    throw InvalidInput("lighting: interreflection radius must be >= 1 texel");
  if (!(interreflection_tolerance >= 0 && interreflection_tolerance < 1))
    throw InvalidInput("lighting: interreflection tolerance must be in [0, 1)");
  SkyParams withSun = sky_params;
  withSun.sun_azimuth = sun_azimuth;
  withSun.sun_elevation = sun_elevation;
  withSun.validate();
}

std::vector<Rgb> Lightmap::radiance() const {
  std::vector<Rgb> out(irradiance.size());
  const Rgb k = albedo * static_cast<float>(1.0 / kPi);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = irradiance[i] * k;
  return out;
}

std::vector<float> sunVisibility(const LightingGeometry& g, double sunAzimuth,
                                 double sunElevation, double sunRadius, Executor& executor,
                                 std::span<const float> sunHorizon) {
  const std::size_t n = g.texels();
  requireSunHorizonFits(g, sunHorizon);
  std::vector<float> v(n);
  AzimuthBlend b = blendFor(sunAzimuth - g.horizons.azimuth(0), g.directions);
  auto p0 = g.horizons.plane(b.k0), p1 = g.horizons.plane(b.k1);
  if (!sunHorizon.empty()) p0 = p1 = sunHorizon, b.t = 0;  // h = p0 exactly
  executor.parallelFor(n, [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      if (g.voids[i]) {
        v[i] = std::numeric_limits<float>::quiet_NaN();
        continue;
      }
      const float h = p0[i] + b.t * (p1[i] - p0[i]);
      v[i] = static_cast<float>(sunVisibleFraction(sunElevation, h, sunRadius));
    }
  });
  return v;
}

Lightmap relight(const LightingGeometry& g, const LightingParams& p, Executor& executor) {
  Lightmap out;
  relight(g, p, executor, out);
  return out;
}

void relight(const LightingGeometry& g, const LightingParams& p, Executor& executor,
             Lightmap& out) {
  startLightmap(g, p, out);
  const DirectLight direct(g, p, executor);
  const int w = g.width;
  // One pass wherever the bounce does not need the whole direct lightmap first (a tolerance's
  // bound does): each row's direct light is finished while it is in cache.
  if (p.interreflection == InterreflectionMode::kNeighbourhood &&
      p.interreflection_tolerance == 0) {
    lightWithNeighbourhood(
        g, p.interreflection_radius, p.albedo, [&](int y, Rgb* row) { direct.row(y, 0, w, row); },
        out.irradiance, out.scratch, executor);
    return;
  }
  const bool local =
      p.interreflection == InterreflectionMode::kLocal && p.interreflection_tolerance == 0;
  executor.parallelFor(static_cast<std::size_t>(g.height), [&](std::size_t y0, std::size_t y1) {
    for (std::size_t y = y0; y < y1; ++y) {
      const std::size_t i = y * w;
      direct.row(static_cast<int>(y), 0, w, out.irradiance.data() + i);
      if (local) applyLocalInterreflection(g, p.albedo, out.irradiance, i, i + w);
    }
  });
  if (!local) addInterreflectionPasses(g, p, executor, out);
}

float linearToSrgb(float x) {
  x = std::clamp(x, 0.0f, 1.0f);
  return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

std::vector<std::uint8_t> encodeSrgb8(std::span<const Rgb> values, double exposure) {
  std::vector<std::uint8_t> out(values.size() * 3);
  const float k = static_cast<float>(exposure);
  for (std::size_t i = 0; i < values.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const float v = values[i][c] * k;
      out[i * 3 + c] = std::isfinite(v)
                           ? static_cast<std::uint8_t>(std::lround(linearToSrgb(v) * 255.0f))
                           : 0;
    }
  return out;
}

}  // namespace terralux
