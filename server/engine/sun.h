// The sun: direct normal irradiance after the atmosphere, the visible fraction of its disc
// above the horizon (soft shadows), and the seed's 256-entry normal table.
#pragma once

#include <array>
#include <cstdint>

#include "engine/color.h"
#include "engine/math.h"

namespace terralux {

// Mean angular radius of the sun's disc (radians): 0.2666 degrees.
inline constexpr double kSunAngularRadius = 0.2666 * kPi / 180.0;
// Solar constant (W/m^2), total solar irradiance at 1 AU.
inline constexpr double kSolarConstant = 1361.0;

// Relative optical air mass at a true elevation (radians), Kasten and Young 1989. Finite for
// every elevation: below the horizon it is the value at 0 (about 38).
double airMass(double elevation);

// Direct normal irradiance (W/m^2 per channel) of the sun at `elevation` (radians) through an
// atmosphere of Linke-like `turbidity` (>= 1; 2 very clear, 3 clear, 6 hazy): Rayleigh
// scattering and an Angstrom aerosol law (beta = 0.04608 T - 0.04586, the relation Preetham
// uses) at 680, 550 and 440 nm. Goes smoothly to 0 as the disc sinks below the horizon.
Rgb directNormalIrradiance(double elevation, double turbidity);

// Visible fraction of the sun's disc, in [0, 1], for a sun at `sunElevation` above a horizon
// at `horizon` (both radians), disc radius `radius` > 0: the area of a disc above a straight
// edge, x = clamp((e - h) / r, -1, 1), V = 1/2 + (x sqrt(1 - x^2) + asin(x)) / pi.
double sunVisibleFraction(double sunElevation, double horizon, double radius);

// The seed's quantised normals: 256 directions on the upper hemisphere (a 16 x 16
// hemi-octahedral grid). Lighting a normal costs one table look-up per frame and texel.
// The largest angle between a normal and its entry is computed by worstAngularError() and
// bounded in sun_test.cpp.
class NormalTable {
 public:
  static constexpr int kSide = 16;
  static constexpr int kEntries = kSide * kSide;

  NormalTable();
  // Entry for a unit normal with z >= 0 (normals below the horizon are folded up).
  std::uint8_t index(const Vec3& n) const;
  const Vec3& normal(int i) const { return normals_[i]; }
  // Largest angle (radians) between a normal and its table entry, over a dense sampling of
  // the hemisphere of slopes up to `maxSlope` (radians).
  double worstAngularError(double maxSlope) const;

 private:
  std::array<Vec3, kEntries> normals_;
};

}  // namespace terralux
