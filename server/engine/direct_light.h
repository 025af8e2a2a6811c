// Direct light (sun with soft shadows + sky) of one relight, set up once per frame and then
// evaluated a row at a time, so that the relight can consume each row while it is in cache.
#pragma once

#include <optional>

#include "engine/lightmap.h"
#include "engine/sky_sums.h"

namespace terralux {

// The two horizon directions around an azimuth (radians from direction 0) and the blend
// between them: the sun's horizon is p0 + t (p1 - p0).
struct AzimuthBlend {
  int k0, k1;
  float t;
};
AzimuthBlend blendFor(double azimuth, int directions);

// InvalidInput unless `sunHorizon` (LightingParams::sun_horizon) is empty or has a value per
// texel of the geometry.
void requireSunHorizonFits(const LightingGeometry& geometry, std::span<const float> sunHorizon);

// Validates the parameters (InvalidInput) and sizes the lightmap for the geometry, its
// interreflection bound reset: the start of every relight.
void startLightmap(const LightingGeometry& geometry, const LightingParams& params, Lightmap& out);

class DirectLight {
 public:
  // Builds the frame's tables (the sky's sector integrals, in parallel on `executor`).
  // `params` must be valid; `geometry` must outlive this.
  DirectLight(const LightingGeometry& geometry, const LightingParams& params,
              Executor& executor);
  // Sun + sky irradiance (W/m^2 per channel) of texels [x0, x1) of row y into out[0, x1 - x0);
  // NaN on voids. The same terms as relightReference before interreflection.
  void row(int y, int x0, int x1, Rgb* out) const;
 private:
  // The sun's irradiance DNI (n . s) V (V the visible part of the disc) on texels
  // [base, base + n) into out[0, n), voids included (they are overwritten).
  template <bool kNormalTable>
  void sunRow(std::size_t base, int n, Rgb* out) const;

  const LightingGeometry& g_;
  LightingParams p_;
  std::optional<SkySums> sky_;
  Rgb dni_;
  bool sunOn_ = false;
  Vec3 s_;
  float cosByEntry_[NormalTable::kEntries] = {};
  AzimuthBlend blend_{};
  float sunClear_ = 0, sunHidden_ = 0;  // horizons below / above these: V = 1 / 0
  const float* sunPlane0_ = nullptr;  // raw horizons of blend_'s two directions
  const float* sunPlane1_ = nullptr;
};

}  // namespace terralux
