#include "engine/direct_light.h"

#include <cmath>
#include <limits>

namespace terralux {

AzimuthBlend blendFor(double azimuth, int directions) {
  double u = std::fmod(azimuth, 2 * kPi);
  if (u < 0) u += 2 * kPi;
  u *= directions / (2 * kPi);
  const int k0 = static_cast<int>(u) % directions;
  return {k0, (k0 + 1) % directions, static_cast<float>(u - std::floor(u))};
}

void startLightmap(const LightingGeometry& g, const LightingParams& p, Lightmap& out) {
  p.validate();
  out.width = g.width;
  out.height = g.height;
  out.albedo = p.albedo;
  out.irradiance.resize(g.texels());
  out.interreflection_bound = 0;
  out.interreflection_skipped = false;
}

DirectLight::DirectLight(const LightingGeometry& g, const LightingParams& p, Executor& executor)
    : g_(g), p_(p) {
  SkyParams skyParams = p.sky_params;
  skyParams.sun_azimuth = p.sun_azimuth;
  skyParams.sun_elevation = p.sun_elevation;
  if (p.sky) sky_.emplace(SkySectorTable(Sky(skyParams), g.directions, &executor,
                                         g.horizons.azimuth(0)));
  dni_ = p.sun ? directNormalIrradiance(p.sun_elevation, skyParams.turbidity) : Rgb{};
  sunOn_ = p.sun && (dni_.r > 0 || dni_.g > 0 || dni_.b > 0);
  s_ = directionFromAngles(p.sun_azimuth, p.sun_elevation);
  // The seed's trick: n . s once per table entry instead of once per texel.
  const NormalTable table;
  for (int e = 0; e < NormalTable::kEntries; ++e)
    cosByEntry_[e] = std::max(0.0f, dot(table.normal(e), s_));
  blend_ = blendFor(p.sun_azimuth - g.horizons.azimuth(0), g.directions);
  // 1e-6 rad inside the edges x = +-1 of sunVisibleFraction, so rounding cannot cross them.
  sunClear_ = static_cast<float>(p.sun_elevation - p.sun_radius - 1e-6);
  sunHidden_ = static_cast<float>(p.sun_elevation + p.sun_radius + 1e-6);
  sunPlane0_ = g.horizons.plane(blend_.k0).data();
  sunPlane1_ = g.horizons.plane(blend_.k1).data();
}

// The sun first (its portable and AVX2 copies compute the same bits as relightReference's
// sunVisibility, so no multiply-add is fused here), then the sky added to the row in cache.
TERRALUX_AVX2_CLONES
void DirectLight::row(int y, int x0, int x1, Rgb* out) const {
  const std::size_t base = static_cast<std::size_t>(y) * g_.width + x0;
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int x = 0; x < x1 - x0; ++x) {
    const std::size_t i = base + x;
    out[x] = g_.voids[i] ? Rgb{nan, nan, nan} : sun(i);
  }
  if (sky_)
    sky_->addRow(g_.normals.data() + base, g_.skyIndex.data() + base * g_.directions,
                 g_.voids.data() + base, x1 - x0, out);
}

}  // namespace terralux
