// Relighting: sun (with soft shadows), sky and interreflection from cached lighting geometry,
// giving a linear RGB lightmap; and its 8-bit sRGB encoding for display.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

#include "engine/color.h"
#include "engine/executor.h"
#include "engine/lighting_geometry.h"
#include "engine/sky.h"
#include "engine/sun.h"

namespace terralux {

enum class InterreflectionMode {
  kNone,
  // E_ir = rho * E_avg * (1 - V): the terrain seen below the horizon is Lambertian and lit
  // like the mean of a window around the texel (summed-area table, O(1) per texel).
  kNeighbourhood,
  // E_total = E_direct / (1 - rho (1 - V)): the same assumption solved for the texel itself.
  kLocal,
};
InterreflectionMode interreflectionFromName(std::string_view name);  // none|neighbourhood|local
std::string_view interreflectionName(InterreflectionMode mode);

struct LightingParams {
  // The sun (radians): azimuth clockwise from true north, elevation above the horizontal.
  double sun_azimuth = radians(180);
  double sun_elevation = radians(45);
  double sun_radius = kSunAngularRadius;  // angular radius of the disc (radians), > 0
  bool sun = true;                         // direct sun on/off
  bool sky = true;                         // sky light on/off
  bool shadows = true;                     // off: the sun reaches every texel facing it
  SkyParams sky_params;                    // model, turbidity, radiances (its sun is ours)
  InterreflectionMode interreflection = InterreflectionMode::kNeighbourhood;
  int interreflection_radius = 16;         // window half-width (texels) for kNeighbourhood
  // > 0: leave interreflection out where interreflectionBound says it changes the lightmap
  // by at most this relative RMS (gentle terrain, dark ground); in [0, 1). The change is
  // bounded over interreflection_texels (empty: all), e.g. a tile inside its apron.
  double interreflection_tolerance = 0;
  SampleRect interreflection_texels;
  Rgb albedo = {0.2f, 0.2f, 0.2f};         // Lambertian reflectance per channel, in [0, 1)
  bool normal_table = false;               // the seed's 256-entry normal table for n . s
  // The horizon at the sun's own azimuth, one value per texel of the geometry (radians, from
  // HorizonMethod::computeAlong at sun_azimuth); empty: interpolated between the two stored
  // directions around the sun, which misplaces a low sun's shadow edges on rugged ground
  // (docs/speed-accuracy.md). Not owned: it must outlive the relight.
  std::span<const float> sun_horizon;
  // Throws InvalidInput naming the first bad value.
  void validate() const;
};

// Linear RGB irradiance (W/m^2 per channel) on the terrain; NaN on voids.
struct Lightmap {
  int width = 0, height = 0;
  std::vector<Rgb> irradiance;
  Rgb albedo;
  // Outgoing radiance of the Lambertian surface, albedo / pi * E (W/m^2/sr per channel).
  std::vector<Rgb> radiance() const;
  // With an interreflection tolerance: the bound on what interreflection changes, and
  // whether it was left out for being within the tolerance.
  double interreflection_bound = 0;
  bool interreflection_skipped = false;
  // Working memory of the interreflection pass, kept for the next relight of this lightmap.
  std::vector<float> scratch;
};

Lightmap relight(const LightingGeometry& geometry, const LightingParams& params,
                 Executor& executor);
// The same into an existing lightmap, reusing its memory (a renderer relighting every frame).
void relight(const LightingGeometry& geometry, const LightingParams& params, Executor& executor,
             Lightmap& out);

// The sun's visible fraction V in [0, 1] per texel from the raw horizon at the sun's azimuth:
// `sunHorizon` where given (as LightingParams::sun_horizon), else interpolated between the two
// neighbouring directions; NaN on voids.
std::vector<float> sunVisibility(const LightingGeometry& geometry, double sunAzimuth,
                                 double sunElevation, double sunRadius, Executor& executor,
                                 std::span<const float> sunHorizon = {});

// sRGB transfer function of a linear value in [0, 1].
float linearToSrgb(float linear);
// 8-bit sRGB, 3 bytes per texel: srgb(clamp(exposure * value, 0, 1)); non-finite -> 0.
std::vector<std::uint8_t> encodeSrgb8(std::span<const Rgb> values, double exposure);

}  // namespace terralux
