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
  // The sun's irradiance on valid texel i: DNI (n . s) V, V the visible part of the disc.
  Rgb sun(std::size_t i) const {
    if (!sunOn_) return {};
    const float cosine =
        p_.normal_table ? cosByEntry_[g_.normalIndex[i]] : std::max(0.0f, dot(g_.normals[i], s_));
    if (!(cosine > 0)) return {};
    const float h = sunPlane0_[i] + blend_.t * (sunPlane1_[i] - sunPlane0_[i]);
    // Clear of the disc by a margin (most texels): the 1 or 0 that sunVisibleFraction gives.
    const float v = !p_.shadows || h < sunClear_ ? 1.0f
                    : h > sunHidden_             ? 0.0f
                                                 : static_cast<float>(sunVisibleFraction(
                                                       p_.sun_elevation, h, p_.sun_radius));
    return dni_ * (cosine * v);
  }

 private:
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
