// Sky light: sky radiance models and the Stewart-Langer horizon integral through per-sector
// tables, plus the sky view factor.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/color.h"
#include "engine/errors.h"
#include "engine/executor.h"
#include "engine/math.h"

namespace terralux {

enum class SkyModelKind { kUniform, kOvercast, kClear };

// Throws InvalidInput for an unknown name (known: uniform, overcast, clear).
SkyModelKind skyModelFromName(std::string_view name);
std::string_view skyModelName(SkyModelKind kind);

struct SkyParams {
  SkyModelKind model = SkyModelKind::kClear;
  // uniform: radiance (W/m^2/sr per channel) of every direction of the sky.
  Rgb uniform_radiance = {30, 30, 30};
  // overcast: zenith radiance (W/m^2/sr, grey); CIE standard overcast L = Lz (1 + 2 sin e) / 3.
  double overcast_zenith_radiance = 40;
  // clear: Preetham et al. 1999, turbidity in [1.7, 10] (2 very clear, 3 clear, 6 hazy).
  double turbidity = 3;
  // The sun (radians): azimuth clockwise from north, elevation above the horizontal.
  double sun_azimuth = kPi;
  double sun_elevation = radians(45);
  // Throws InvalidInput naming the first bad value.
  void validate() const;
};

// Sky radiance L(azimuth, elevation), W/m^2/sr per channel, for elevations in [0, pi/2].
class Sky {
 public:
  explicit Sky(const SkyParams& params);
  Rgb radiance(double azimuth, double elevation) const;
  // The terms of radiance() that depend on the elevation alone, for many azimuths at one
  // elevation (a sector table's nodes): radiance(sin az, cos az, at(e)) is radiance(az, e)
  // bit for bit, with a third of the library calls.
  struct Elevation {
    double sinRaw = 0;           // sin e (the overcast sky's)
    double cosE = 0, sinE = 0;   // of max(e, 0)
    double perezTheta[3] = {};   // the clear sky's 1 + a exp(b / cos theta) per channel
  };
  Elevation at(double elevation) const;
  Rgb radiance(double sinAzimuth, double cosAzimuth, const Elevation& e) const;
  const SkyParams& params() const { return params_; }

 private:
  SkyParams params_;
  // Preetham state: zenith values and distribution coefficients for Y, x, y.
  double zenith_[3] = {};
  double coeff_[3][5] = {};
  double thetaSun_ = 0;
  double twilight_ = 1;  // fades the clear sky as the sun sets
  double perezAtZenith_[3] = {};
  Vec3 sunDirection_;
};

// Per-sector integrals of the sky for D sectors of width 2 pi / D centred on the horizon
// directions, tabulated against the effective horizon h in [0, pi/2]:
//   F_k(h) = integral over the sector and e in [h, pi/2] of L cos^2(e),
//   G_k(h) = same of L sin(e) cos(e),
// so that a surface of normal n under effective horizons h_k receives
//   E = sum_k a_k F_k(h_k) + n_z G_k(h_k),  a_k = n_x sin(phi_k) + n_y cos(phi_k).
// Built once per sky state (a few milliseconds); a texel then costs D look-ups. Entries are
// spaced 0.088 degrees apart and looked up by nearest index (horizonIndex), which moves the
// sky view factor by less than 5e-4.
class SkySectorTable {
 public:
  static constexpr int kEntries = 1024;
  // One entry: F (r, g, b), G (r, g, b) and two zeros, one 32-byte vector.
  typedef float Entry __attribute__((vector_size(32)));

  // Sectors are integrated in parallel when an executor is given. Sector k is centred on
  // azimuth offset + k * 2 pi / directions (radians, the horizons' own: HorizonField::azimuth).
  SkySectorTable(const Sky& sky, int directions, Executor* executor = nullptr,
                 double offset = 0);

  int directions() const { return directions_; }
  // The table index of an effective horizon (radians, clamped to [0, pi/2]).
  static std::uint16_t horizonIndex(float h) {
    const float u = std::clamp(h * static_cast<float>((kEntries - 1) / kHalfPi), 0.0f,
                               static_cast<float>(kEntries - 1));
    return static_cast<std::uint16_t>(u + 0.5f);
  }
  // Irradiance for a normal and its D effective-horizon indices.
  Rgb irradiance(const Vec3& n, const std::uint16_t* index) const;
  // The same from D effective horizons (radians, at effective[k * stride]).
  Rgb irradiance(const Vec3& n, std::span<const float> effective, std::size_t stride) const;
  const Entry& entry(int k, int j) const { return table_[k * kEntries + j]; }
  // sin and cos of sector k's centre azimuth, as irradiance weighs its F terms with them.
  float sinAzimuth(int k) const { return sinAz_[k]; }
  float cosAzimuth(int k) const { return cosAz_[k]; }

 private:
  int directions_;
  std::vector<Entry> table_;
  std::vector<float> sinAz_, cosAz_;
};

// Sky view factor, in [0, 1]: the cosine-weighted fraction of the hemisphere above the normal
// that sees the sky, from D effective horizons (radians), in closed form per sector:
// (1/pi) sum_k dphi [a_k (pi/2 - h - sin h cos h) + n_z cos^2 h] / 2. 1 on open flat ground,
// (1 + cos b) / 2 on an infinite plane of slope b.
// One sector's term of that sum, for a_k = n_x sin(phi_k) + n_y cos(phi_k) and its horizon.
// (sine and cosine in float: 1e-7 of an SVF, and half the time of double's)
inline double skyViewSector(double a, double nz, float h) {
  const double ch = std::cos(h), sh = std::sin(h);
  return a * (kHalfPi - h - sh * ch) + nz * ch * ch;
}
// The sky view factor from the sum of the D sector terms.
inline float skyViewFromSectors(double sum, int directions) {
  // Rounding aside, each sector's integrand n.w is >= 0 above the tangent-plane clamp.
  return static_cast<float>(std::clamp(sum / directions, 0.0, 1.0));
}
float skyViewFactor(const Vec3& n, std::span<const float> effective, std::size_t stride,
                    int directions);

}  // namespace terralux
