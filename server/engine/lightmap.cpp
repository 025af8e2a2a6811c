#include "engine/lightmap.h"

#include <cmath>
#include <optional>

#include "engine/interreflection.h"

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

namespace {
// The two directions around an azimuth (radians from direction 0) and the blend between them.
struct AzimuthBlend {
  int k0, k1;
  float t;
};
AzimuthBlend blendFor(double azimuth, int directions) {
  double u = std::fmod(azimuth, 2 * kPi);
  if (u < 0) u += 2 * kPi;
  u *= directions / (2 * kPi);
  const int k0 = static_cast<int>(u) % directions;
  return {k0, (k0 + 1) % directions, static_cast<float>(u - std::floor(u))};
}
}  // namespace

std::vector<float> sunVisibility(const LightingGeometry& g, double sunAzimuth,
                                 double sunElevation, double sunRadius, Executor& executor) {
  const std::size_t n = g.texels();
  std::vector<float> v(n);
  const AzimuthBlend b = blendFor(sunAzimuth - g.horizons.azimuth(0), g.directions);
  const auto p0 = g.horizons.plane(b.k0), p1 = g.horizons.plane(b.k1);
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
  p.validate();
  const std::size_t n = g.texels();
  out.width = g.width;
  out.height = g.height;
  out.albedo = p.albedo;
  out.irradiance.resize(n);

  SkyParams skyParams = p.sky_params;
  skyParams.sun_azimuth = p.sun_azimuth;
  skyParams.sun_elevation = p.sun_elevation;
  std::optional<SkySectorTable> skyTable;
  if (p.sky) skyTable.emplace(Sky(skyParams), g.directions, &executor, g.horizons.azimuth(0));

  const Rgb dni = p.sun ? directNormalIrradiance(p.sun_elevation, skyParams.turbidity) : Rgb{};
  const bool sunOn = p.sun && (dni.r > 0 || dni.g > 0 || dni.b > 0);
  const Vec3 s = directionFromAngles(p.sun_azimuth, p.sun_elevation);
  // The seed's trick: n . s once per table entry instead of once per texel.
  const NormalTable table;
  float cosByEntry[NormalTable::kEntries];
  for (int e = 0; e < NormalTable::kEntries; ++e)
    cosByEntry[e] = std::max(0.0f, dot(table.normal(e), s));

  const AzimuthBlend b = blendFor(p.sun_azimuth - g.horizons.azimuth(0), g.directions);
  const auto p0 = g.horizons.plane(b.k0), p1 = g.horizons.plane(b.k1);
  const float nan = std::numeric_limits<float>::quiet_NaN();

  executor.parallelFor(n, [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      if (g.voids[i]) {
        out.irradiance[i] = {nan, nan, nan};
        continue;
      }
      Rgb e;
      if (sunOn) {
        const float cosine =
            p.normal_table ? cosByEntry[g.normalIndex[i]] : std::max(0.0f, dot(g.normals[i], s));
        if (cosine > 0) {
          const float h = p0[i] + b.t * (p1[i] - p0[i]);
          const float v = p.shadows ? static_cast<float>(sunVisibleFraction(
                                          p.sun_elevation, h, p.sun_radius))
                                    : 1.0f;
          e += dni * (cosine * v);
        }
      }
      if (skyTable)
        e += skyTable->irradiance(g.normals[i], g.skyIndex.data() + i * g.directions);
      out.irradiance[i] = e;
    }
  });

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
