#include "engine/direct_light.h"

#include <algorithm>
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

void requireSunHorizonFits(const LightingGeometry& g, std::span<const float> sunHorizon) {
  if (!sunHorizon.empty() && sunHorizon.size() != g.texels())
    throw InvalidInput("lighting: the sun's horizon has " + std::to_string(sunHorizon.size()) +
                       " values for " + std::to_string(g.texels()) + " texels");
}

void startLightmap(const LightingGeometry& g, const LightingParams& p, Lightmap& out) {
  p.validate();
  out.width = g.width;
  out.height = g.height;
  out.albedo = p.albedo;
  requireSunHorizonFits(g, p.sun_horizon);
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
  if (!p.sun_horizon.empty()) {  // the sun's own horizon: h = p0 + 0 (p0 - p0), exactly p0
    sunPlane0_ = sunPlane1_ = p.sun_horizon.data();
    blend_.t = 0;
  }
}

// Branch-free over the row: V is 1 or 0 clear of the disc by a margin (most texels: the 1
// or 0 that sunVisibleFraction gives); the few texels in the penumbra are noted and done
// after, with sunVisibleFraction as the reference does.
template <bool kNormalTable>
[[gnu::always_inline]] inline void DirectLight::sunRow(std::size_t base, int n, Rgb* out) const {
  const float* p0 = sunPlane0_ + base;
  const float* p1 = sunPlane1_ + base;
  const bool shadows = p_.shadows;
  constexpr int kChunk = 256;
  int penumbra[kChunk];
  for (int c0 = 0; c0 < n; c0 += kChunk) {
    const int c1 = std::min(n, c0 + kChunk);
    int count = 0;
    for (int x = c0; x < c1; ++x) {
      const std::size_t i = base + x;
      const float cosine = kNormalTable ? cosByEntry_[g_.normalIndex[i]]
                                        : std::max(0.0f, dot(g_.normals[i], s_));
      const float h = p0[x] + blend_.t * (p1[x] - p0[x]);
      const bool clear = !shadows || h < sunClear_;
      const float v = clear ? 1.0f : 0.0f;
      penumbra[count] = x;
      count += !clear && !(h > sunHidden_) && cosine > 0;
      out[x] = dni_ * (cosine * v);
    }
    for (int j = 0; j < count; ++j) {
      const int x = penumbra[j];
      const std::size_t i = base + x;
      const float cosine = kNormalTable ? cosByEntry_[g_.normalIndex[i]]
                                        : std::max(0.0f, dot(g_.normals[i], s_));
      const float h = p0[x] + blend_.t * (p1[x] - p0[x]);
      const float v =
          static_cast<float>(sunVisibleFraction(p_.sun_elevation, h, p_.sun_radius));
      out[x] = dni_ * (cosine * v);
    }
  }
}

// The sun first (its portable and AVX2 copies compute the same bits as relightReference's
// sunVisibility, so no multiply-add is fused here), then the sky added to the row in cache.
TERRALUX_AVX2_CLONES
void DirectLight::row(int y, int x0, int x1, Rgb* out) const {
  const std::size_t base = static_cast<std::size_t>(y) * g_.width + x0;
  const int n = x1 - x0;
  if (!sunOn_)
    std::fill(out, out + n, Rgb{});
  else if (p_.normal_table)
    sunRow<true>(base, n, out);
  else
    sunRow<false>(base, n, out);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::uint8_t* voids = g_.voids.data() + base;
  for (int x = 0; x < n; ++x)
    if (voids[x]) out[x] = {nan, nan, nan};
  if (sky_)
    sky_->addRow(g_.normals.data() + base, g_.skyIndex.data() + base * g_.directions, voids, n,
                 out);
}

}  // namespace terralux
