#include "engine/lighting_geometry.h"

#include <cmath>

#include "engine/sky.h"
#include "engine/sun.h"

namespace terralux {

LightingGeometry::LightingGeometry(const Heightfield& field, HorizonField h, Executor& executor)
    : width(field.width()), height(field.height()), directions(h.directions()),
      horizons(std::move(h)) {
  if (horizons.width() != width || horizons.height() != height)
    throw InvalidInput("lighting: horizons and heightfield differ in size");
  normals = computeNormals(field);
  const std::size_t n = texels();
  skyIndex.resize(n * directions);
  svf.resize(n);
  voids.assign(field.voidMask().begin(), field.voidMask().end());
  normalIndex.resize(n);
  derive({}, executor);
}

namespace {

// sin and cos of each direction's azimuth, for a_k = n_x sin(phi_k) + n_y cos(phi_k).
struct DirectionTrig {
  std::vector<double> sinAz, cosAz;
  explicit DirectionTrig(const HorizonField& horizons)
      : sinAz(horizons.directions()), cosAz(horizons.directions()) {
    for (int k = 0; k < horizons.directions(); ++k) {
      sinAz[k] = std::sin(horizons.azimuth(k));
      cosAz[k] = std::cos(horizons.azimuth(k));
    }
  }
};

// Texel i's sky view factor, handing each direction's effective horizon max(h_k, t_k, 0) to
// effective(k, value) on the way. The SVF's sector terms are summed here, with a_k and the
// effective horizons at hand (skyViewFactor would compute a_k's sines again: a third of this
// loop's time).
template <class Effective>
float texelSky(const HorizonField& horizons, const DirectionTrig& trig, const Vec3& nrm,
               bool isVoid, std::size_t i, Effective&& effective) {
  double svfSum = 0;
  for (int k = 0; k < horizons.directions(); ++k) {
    const double a = nrm.x * trig.sinAz[k] + nrm.y * trig.cosAz[k];
    // The texel's own tangent plane (fastAtan: within 1.2e-5 rad, a tenth of a table step).
    const double tangent = fastAtan(static_cast<float>(-a / nrm.z));
    const double raw = horizons.plane(k)[i];
    // Voids get the tangent plane so that the arithmetic stays finite; they are masked.
    const double hk = std::isfinite(raw) ? raw : tangent;
    const float e = static_cast<float>(std::max({hk, tangent, 0.0}));
    effective(k, e);
    svfSum += skyViewSector(a, nrm.z, e);
  }
  return isVoid ? std::numeric_limits<float>::quiet_NaN()
                : skyViewFromSectors(svfSum, horizons.directions());
}

}  // namespace

void LightingGeometry::derive(std::span<const std::uint8_t> only, Executor& executor) {
  const NormalTable table;
  const DirectionTrig trig(horizons);
  executor.parallelFor(texels(), [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      if (!only.empty() && !only[i]) continue;
      normalIndex[i] = table.index(normals[i]);
      std::uint16_t* sky = skyIndex.data() + i * directions;
      svf[i] = texelSky(horizons, trig, normals[i], voids[i], i,
                        [&](int k, float e) { sky[k] = SkySectorTable::horizonIndex(e); });
    }
  });
}

BigVector<float> skyViewFactors(std::span<const Vec3> normals, std::span<const std::uint8_t> voids,
                                const HorizonField& horizons, Executor& executor) {
  const std::size_t n = horizons.texels();
  if (normals.size() != n || voids.size() != n)
    throw InvalidInput("sky view factor: normals, voids and horizons differ in size");
  const DirectionTrig trig(horizons);
  BigVector<float> svf(n);
  executor.parallelFor(n, [&](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i)
      svf[i] = texelSky(horizons, trig, normals[i], voids[i] != 0, i, [](int, float) {});
  });
  return svf;
}

BigVector<float> skyViewFactors(const Heightfield& field, const HorizonField& horizons,
                                Executor& executor) {
  if (horizons.width() != field.width() || horizons.height() != field.height())
    throw InvalidInput("sky view factor: horizons and heightfield differ in size");
  const BigVector<Vec3> normals = computeNormals(field);
  return skyViewFactors(normals, field.voidMask(), horizons, executor);
}

LightingGeometry LightingGeometry::window(int x0, int y0, int w, int h) const {
  if (x0 < 0 || y0 < 0 || w < 1 || h < 1 || x0 + w > width || y0 + h > height)
    throw InvalidInput("lighting: window outside the geometry");
  LightingGeometry out;
  out.width = w;
  out.height = h;
  out.directions = directions;
  out.horizons = HorizonField(directions, w, h);
  for (int k = 0; k < directions; ++k) out.horizons.setAzimuth(k, horizons.azimuth(k));
  const std::size_t n = out.texels(), d = static_cast<std::size_t>(directions);
  out.skyIndex.resize(n * d);
  out.normals.resize(n);
  out.svf.resize(n);
  out.voids.resize(n);
  out.normalIndex.resize(n);
  for (int r = 0; r < h; ++r) {
    const std::size_t src = static_cast<std::size_t>(y0 + r) * width + x0;
    const std::size_t dst = static_cast<std::size_t>(r) * w;
    for (int k = 0; k < directions; ++k)
      std::copy_n(horizons.plane(k).data() + src, w, out.horizons.plane(k).data() + dst);
    std::copy_n(skyIndex.data() + src * d, w * d, out.skyIndex.data() + dst * d);
    std::copy_n(normals.data() + src, w, out.normals.data() + dst);
    std::copy_n(svf.data() + src, w, out.svf.data() + dst);
    std::copy_n(voids.data() + src, w, out.voids.data() + dst);
    std::copy_n(normalIndex.data() + src, w, out.normalIndex.data() + dst);
  }
  return out;
}

}  // namespace terralux
