#include "engine/sun.h"

#include <cmath>

namespace terralux {

double airMass(double elevation) {
  const double zenithDeg = 90.0 - degrees(std::max(elevation, 0.0));
  return 1.0 / (std::cos(radians(zenithDeg)) + 0.50572 * std::pow(96.07995 - zenithDeg, -1.6364));
}

Rgb directNormalIrradiance(double elevation, double turbidity) {
  const double beta = std::max(0.0, 0.04608 * turbidity - 0.04586);  // Angstrom turbidity
  constexpr double kWavelengthUm[3] = {0.680, 0.550, 0.440};
  const double am = airMass(elevation);
  // The disc's centre below the horizon: fade out over one degree so that light is continuous
  // in the sun's elevation (summits can still see it; the air mass there is large anyway).
  const double fade = std::clamp((elevation + radians(1.0)) / radians(1.0), 0.0, 1.0);
  Rgb e;
  for (int c = 0; c < 3; ++c) {
    const double lambda = kWavelengthUm[c];
    const double rayleigh = 0.008735 * std::pow(lambda, -4.08);
    const double aerosol = beta * std::pow(lambda, -1.3);
    e[c] = static_cast<float>(kSolarConstant * fade * std::exp(-am * (rayleigh + aerosol)));
  }
  return e;
}

double sunVisibleFraction(double sunElevation, double horizon, double radius) {
  const double x = (sunElevation - horizon) / radius;
  if (x >= 1) return 1;  // the whole disc clears the horizon (most texels: no asin)
  if (x <= -1) return 0;
  return std::clamp(0.5 + (x * std::sqrt(1.0 - x * x) + std::asin(x)) / kPi, 0.0, 1.0);
}

namespace {
// Hemi-octahedral map: z >= 0 hemisphere <-> square [-1, 1]^2 (rotated diamond).
void encode(const Vec3& n, double& u, double& v) {
  const double l1 = std::fabs(n.x) + std::fabs(n.y) + std::fabs(n.z);
  const double px = n.x / l1, py = n.y / l1;
  u = px + py;
  v = px - py;
}
Vec3 decode(double u, double v) {
  const double px = (u + v) / 2, py = (u - v) / 2;
  const double pz = 1.0 - std::fabs(px) - std::fabs(py);
  return normalize({static_cast<float>(px), static_cast<float>(py), static_cast<float>(pz)});
}
}  // namespace

NormalTable::NormalTable() {
  for (int j = 0; j < kSide; ++j)
    for (int i = 0; i < kSide; ++i)
      normals_[j * kSide + i] =
          decode(-1.0 + (i + 0.5) * 2.0 / kSide, -1.0 + (j + 0.5) * 2.0 / kSide);
}

std::uint8_t NormalTable::index(const Vec3& n) const {
  double u, v;
  encode({n.x, n.y, std::fabs(n.z)}, u, v);
  const int i = std::clamp(static_cast<int>((u + 1.0) * 0.5 * kSide), 0, kSide - 1);
  const int j = std::clamp(static_cast<int>((v + 1.0) * 0.5 * kSide), 0, kSide - 1);
  return static_cast<std::uint8_t>(j * kSide + i);
}

double NormalTable::worstAngularError(double maxSlope) const {
  double worst = 0;
  constexpr int kSlopes = 200, kAspects = 720;
  for (int s = 0; s <= kSlopes; ++s) {
    const double slope = maxSlope * s / kSlopes;
    for (int a = 0; a < kAspects; ++a) {
      const double aspect = 2 * kPi * a / kAspects;
      const Vec3 n{static_cast<float>(std::sin(slope) * std::sin(aspect)),
                   static_cast<float>(std::sin(slope) * std::cos(aspect)),
                   static_cast<float>(std::cos(slope))};
      const Vec3& q = normals_[index(n)];
      worst = std::max(worst, std::acos(std::clamp(static_cast<double>(dot(n, q)), -1.0, 1.0)));
    }
  }
  return worst;
}

}  // namespace terralux
