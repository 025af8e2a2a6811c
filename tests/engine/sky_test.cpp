#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <random>
#include <utility>

#include "engine/sky.h"
#include "engine/sun.h"

namespace terralux {
namespace {

// A horizontal receiver under a constant horizon h: SVF = cos^2 h (closed form, exact per
// sector for any D).
TEST(SkyViewFactor, ConstantHorizonIsCosSquared) {
  const Vec3 up{0, 0, 1};
  for (int d : {4, 16, 37}) {
    for (double hDeg : {0.0, 10.0, 45.0, 80.0}) {
      const std::vector<float> h(d, static_cast<float>(radians(hDeg)));
      const double c = std::cos(radians(hDeg));
      EXPECT_NEAR(skyViewFactor(up, h, 1, d), c * c, 1e-6) << d << " " << hDeg;
    }
  }
}

// Tables against closed forms for the sun-independent skies on an open horizontal surface:
// uniform L gives pi L; CIE overcast Lz (1 + 2 sin e) / 3 gives 7 pi Lz / 9.
TEST(SkySectorTable, OpenGroundMatchesClosedForms) {
  const std::vector<float> open(16, 0.0f);
  SkyParams p;
  p.model = SkyModelKind::kUniform;
  p.uniform_radiance = {10, 20, 30};
  const Rgb u = SkySectorTable(Sky(p), 16).irradiance({0, 0, 1}, open, 1);
  EXPECT_NEAR(u.r, kPi * 10, 1e-3);
  EXPECT_NEAR(u.b, kPi * 30, 1e-3);
  p.model = SkyModelKind::kOvercast;
  p.overcast_zenith_radiance = 50;
  const Rgb o = SkySectorTable(Sky(p), 16).irradiance({0, 0, 1}, open, 1);
  EXPECT_NEAR(o.g, 7 * kPi * 50 / 9, 1e-2);
}

// For random normals and horizons: uniform-sky irradiance never exceeds pi L, equals
// pi L SVF, and SVF stays in [0, 1].
TEST(SkySectorTable, UniformSkyIsPiLTimesSkyViewFactor) {
  SkyParams p;
  p.model = SkyModelKind::kUniform;
  p.uniform_radiance = {7, 7, 7};
  const int d = 16;
  const SkySectorTable table(Sky(p), d);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> unit(0, 1);
  for (int trial = 0; trial < 2000; ++trial) {
    const double slope = radians(80) * unit(rng), aspect = 2 * kPi * unit(rng);
    const Vec3 n{static_cast<float>(std::sin(slope) * std::sin(aspect)),
                 static_cast<float>(std::sin(slope) * std::cos(aspect)),
                 static_cast<float>(std::cos(slope))};
    std::vector<float> h(d);
    for (int k = 0; k < d; ++k) {
      const double az = 2 * kPi * k / d;
      const double t = std::atan(-(n.x * std::sin(az) + n.y * std::cos(az)) / n.z);
      h[k] = static_cast<float>(std::max({t, 0.0, radians(70) * unit(rng) * unit(rng)}));
    }
    const float svf = skyViewFactor(n, h, 1, d);
    const Rgb e = table.irradiance(n, h, 1);
    ASSERT_GE(svf, 0.0f);
    ASSERT_LE(svf, 1.0f);
    EXPECT_LE(e.g, kPi * 7 * (1 + 1e-5));
    EXPECT_NEAR(e.g, kPi * 7 * svf, 5e-4 * kPi * 7);  // the look-up's bound (sky.h)
  }
}

// Preetham's clear sky: positive everywhere, brightest around the sun, blue at the zenith
// when the sun is high, and brighter overall with a higher sun.
TEST(ClearSky, ShapeAndColour) {
  SkyParams p;
  p.model = SkyModelKind::kClear;
  p.turbidity = 3;
  p.sun_azimuth = radians(180);
  p.sun_elevation = radians(40);
  const Sky sky(p);
  const Rgb nearSun = sky.radiance(radians(180), radians(45));
  const Rgb opposite = sky.radiance(radians(0), radians(45));
  const Rgb zenith = sky.radiance(0, radians(90));
  EXPECT_GT(nearSun.g, 2 * opposite.g);
  EXPECT_GT(zenith.b, zenith.r);
  for (int a = 0; a < 360; a += 15)
    for (int e = 0; e <= 90; e += 5) {
      const Rgb l = sky.radiance(radians(a), radians(e));
      ASSERT_TRUE(std::isfinite(l.r) && std::isfinite(l.g) && std::isfinite(l.b));
      // Strictly: the conversion clamps at 0, so a channel that went negative would read 0.
      EXPECT_GT(l.r, 0) << a << " " << e;
      EXPECT_GT(l.g, 0) << a << " " << e;
      EXPECT_GT(l.b, 0) << a << " " << e;
    }
  const std::vector<float> open(16, 0.0f);
  SkyParams low = p;
  low.sun_elevation = radians(10);
  const float eHigh = SkySectorTable(sky, 16).irradiance({0, 0, 1}, open, 1).g;
  const float eLow = SkySectorTable(Sky(low), 16).irradiance({0, 0, 1}, open, 1).g;
  EXPECT_GT(eHigh, eLow);
  // Diffuse horizontal irradiance of a clear sky at 40 degrees: tens to a few hundred W/m^2.
  EXPECT_GT(eHigh, 40);
  EXPECT_LT(eHigh, 300);
}

// Preetham, Shirley and Smits 1999 ("A practical analytic model for daylight"), appendix A.2,
// as published: the Perez distribution F(theta, gamma) = (1 + A e^(B / cos theta))
// (1 + C e^(D gamma) + E cos^2 gamma) with the luminance coefficients A..E linear in T, the
// zenith luminance Y_z = (4.0453 T - 4.9710) tan chi - 0.2155 T + 2.4192 kcd/m^2,
// chi = (4/9 - T/120)(pi - 2 theta_s), and the zenith chromaticity x_z, y_z = [T^2 T 1] M
// [theta_s^3 theta_s^2 theta_s 1]^T with the paper's two 3 x 4 matrices. The sky's radiance,
// turned back into luminance and chromaticity with the IEC 61966-2-1 linear-sRGB-to-XYZ matrix
// and the 120 lm/W the engine documents, must give Y = Y_z F(theta, gamma) / F(0, theta_s).
// Tolerance 0.1 % (the 4-digit matrices of the standard are inverses to about 1e-4; measured
// 5e-5). The diffuse horizontal illuminance from the sector tables must equal that luminance
// integrated here (midpoint rule, 1 degree steps) over the hemisphere, L cos(zenith) d omega,
// within 0.2 % (measured 9e-5).
struct Preetham {
  double t, thetaS;
  double perezY(double theta, double gamma) const {
    const double a = 0.1787 * t - 1.4630, b = -0.3554 * t + 0.4275, c = -0.0227 * t + 5.3251,
                 d = 0.1206 * t - 2.5771, e = -0.0670 * t + 0.3703;
    return (1 + a * std::exp(b / std::cos(theta))) *
           (1 + c * std::exp(d * gamma) + e * std::cos(gamma) * std::cos(gamma));
  }
  double zenithY() const {  // cd/m^2
    const double chi = (4.0 / 9.0 - t / 120.0) * (kPi - 2 * thetaS);
    return 1000 * ((4.0453 * t - 4.9710) * std::tan(chi) - 0.2155 * t + 2.4192);
  }
  // Luminance (cd/m^2) towards (azimuth, elevation) for a sun at azimuth 180 degrees.
  double luminance(double azimuth, double elevation) const {
    const Vec3 view = directionFromAngles(azimuth, elevation);
    const Vec3 sun = directionFromAngles(kPi, kHalfPi - thetaS);
    const double gamma = std::acos(std::clamp(static_cast<double>(dot(view, sun)), -1.0, 1.0));
    return zenithY() * perezY(kHalfPi - elevation, gamma) / perezY(0, thetaS);
  }
  double horizontalIlluminance() const {  // lux
    const double step = radians(1);
    double sum = 0;
    for (int i = 0; i < 90; ++i)
      for (int j = 0; j < 360; ++j) {
        const double e = (i + 0.5) * step;
        sum += luminance((j + 0.5) * step, e) * std::sin(e) * std::cos(e) * step * step;
      }
    return sum;
  }
  double zenithChromaticity(const double m[3][4]) const {
    const double tt[3] = {t * t, t, 1}, th[4] = {std::pow(thetaS, 3), thetaS * thetaS, thetaS, 1};
    double sum = 0;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) sum += tt[i] * m[i][j] * th[j];
    return sum;
  }
};
constexpr double kZenithX[3][4] = {{0.00166, -0.00375, 0.00209, 0},
                                   {-0.02903, 0.06377, -0.03202, 0.00394},
                                   {0.11693, -0.21196, 0.06052, 0.25886}};
constexpr double kZenithY[3][4] = {{0.00275, -0.00610, 0.00317, 0},
                                   {-0.04214, 0.08970, -0.04153, 0.00516},
                                   {0.15346, -0.26756, 0.06670, 0.26688}};

// CIE XYZ (cd/m^2) of a linear-sRGB radiance, IEC 61966-2-1 matrix, 120 lm/W.
std::array<double, 3> xyzOf(const Rgb& l) {
  const double k = 120;
  return {k * (0.4124 * l.r + 0.3576 * l.g + 0.1805 * l.b),
          k * (0.2126 * l.r + 0.7152 * l.g + 0.0722 * l.b),
          k * (0.0193 * l.r + 0.1192 * l.g + 0.9505 * l.b)};
}

TEST(ClearSky, MatchesPreethamZenithValuesAndLuminanceDistribution) {
  for (const double t : {2.0, 3.0, 6.0})
    for (const double sunElevationDeg : {15.0, 40.0, 70.0}) {
      SkyParams p;
      p.model = SkyModelKind::kClear;
      p.turbidity = t;
      p.sun_azimuth = radians(180);
      p.sun_elevation = radians(sunElevationDeg);
      const Sky sky(p);
      const Preetham ref{t, radians(90 - sunElevationDeg)};
      const auto zenith = xyzOf(sky.radiance(0, kHalfPi));
      const double sum = zenith[0] + zenith[1] + zenith[2];
      EXPECT_NEAR(zenith[1], ref.zenithY(), 1e-3 * ref.zenithY()) << t << " " << sunElevationDeg;
      EXPECT_NEAR(zenith[0] / sum, ref.zenithChromaticity(kZenithX), 5e-4) << t;
      EXPECT_NEAR(zenith[1] / sum, ref.zenithChromaticity(kZenithY), 5e-4) << t;
      // Away from the zenith: near the sun, 90 degrees from it, opposite it low down.
      for (const auto& [az, el] :
           {std::pair{180.0, sunElevationDeg + 10}, std::pair{90.0, 30.0}, std::pair{0.0, 10.0}}) {
        const double expected = ref.luminance(radians(az), radians(el));
        EXPECT_NEAR(xyzOf(sky.radiance(radians(az), radians(el)))[1], expected, 1e-3 * expected)
            << "T " << t << ", sun " << sunElevationDeg << ", view " << az << " " << el;
      }
      const std::vector<float> open(16, 0.0f);
      const double illuminance = xyzOf(SkySectorTable(sky, 16).irradiance({0, 0, 1}, open, 1))[1];
      EXPECT_NEAR(illuminance, ref.horizontalIlluminance(), 2e-3 * ref.horizontalIlluminance())
          << "T " << t << ", sun " << sunElevationDeg;
    }
}

// The sky's colour away from the zenith: Preetham's chromaticity distributions, x and y each
// Perez's F with its own coefficients (the paper's appendix A.2, written here: x A = -0.0193 T
// - 0.2592 ... ), x = x_z F_x(theta, gamma) / F_x(0, theta_s). Near the sun, across the sky,
// opposite it low down, and at the horizon; within 1e-3 in x and y (measured 2e-5 to 3e-4).
TEST(ClearSky, ChromaticityAwayFromTheZenithIsPreethamsDistribution) {
  auto perez = [](const double (&k)[5], double theta, double gamma) {
    return (1 + k[0] * std::exp(k[1] / std::cos(theta))) *
           (1 + k[2] * std::exp(k[3] * gamma) + k[4] * std::cos(gamma) * std::cos(gamma));
  };
  int checked = 0;
  for (const double t : {2.0, 3.0, 5.0})
    for (const double sunElevationDeg : {10.0, 35.0, 65.0}) {
      SkyParams p;
      p.model = SkyModelKind::kClear;
      p.turbidity = t;
      p.sun_azimuth = radians(180);
      p.sun_elevation = radians(sunElevationDeg);
      const Sky sky(p);
      const Preetham ref{t, radians(90 - sunElevationDeg)};
      const double kx[5] = {-0.0193 * t - 0.2592, -0.0665 * t + 0.0008, -0.0004 * t + 0.2125,
                            -0.0641 * t - 0.8989, -0.0033 * t + 0.0452};
      const double ky[5] = {-0.0167 * t - 0.2608, -0.0950 * t + 0.0092, -0.0079 * t + 0.2102,
                            -0.0441 * t - 1.6537, -0.0109 * t + 0.0529};
      const Vec3 sun = directionFromAngles(kPi, kHalfPi - ref.thetaS);
      for (const auto& [az, el] : {std::pair{180.0, sunElevationDeg + 8}, std::pair{90.0, 30.0},
                                   std::pair{0.0, 10.0}, std::pair{270.0, 60.0}, std::pair{45.0, 1.0}}) {
        const Vec3 view = directionFromAngles(radians(az), radians(el));
        const double gamma = std::acos(std::clamp(static_cast<double>(dot(view, sun)), -1.0, 1.0));
        const double theta = kHalfPi - radians(el);
        const double x = ref.zenithChromaticity(kZenithX) * perez(kx, theta, gamma) / perez(kx, 0, ref.thetaS);
        const double y = ref.zenithChromaticity(kZenithY) * perez(ky, theta, gamma) / perez(ky, 0, ref.thetaS);
        const auto xyz = xyzOf(sky.radiance(radians(az), radians(el)));
        const double sum = xyz[0] + xyz[1] + xyz[2];
        EXPECT_NEAR(xyz[0] / sum, x, 1e-3) << "x: T " << t << ", sun " << sunElevationDeg << ", view " << az << " " << el;
        EXPECT_NEAR(xyz[1] / sum, y, 1e-3) << "y: T " << t << ", sun " << sunElevationDeg << ", view " << az << " " << el;
        ++checked;
      }
    }
  EXPECT_EQ(checked, 45);
}

// Direct normal irradiance against published atmospheric optics, per channel (680, 550, 440
// nm): the slant optical depth -ln(DNI / E0) is m(e) (tau_R + beta lambda^-1.3), with
//  - m, the relative optical air mass of the ISO standard atmosphere by true elevation, from
//    Kasten and Young 1989 (Appl. Opt. 28, 4735), Table II: 1 at the zenith, 5.5841 at 10,
//    10.3164 at 5, 26.2595 at 1 and 38.0868 at 0 degrees (their approximation formula stays
//    within 0.5 % of the table; plain 1 / cos z is 3 % high at 10 degrees, 11 % at 5);
//  - tau_R, the Rayleigh optical depth at sea level, from Bodhaine et al. 1999 (J. Atmos.
//    Oceanic Technol. 16, 1854), eq. 30; the lambda^-4.08 law the engine uses is 2.6 to 3.1 %
//    above it at these wavelengths, so tau_R is allowed 3.5 %;
//  - the Angstrom aerosol term with alpha = 1.3 and beta = 0.04608 T - 0.04586 (Preetham 1999).
TEST(DirectNormalIrradiance, MatchesPublishedAirMassAndExtinction) {
  auto rayleigh = [](double um) {
    const double l2 = um * um;
    return 0.0021520 * (1.0455996 - 341.29061 / l2 - 0.90230850 * l2) /
           (1 + 0.0027059889 / l2 - 85.968563 * l2);
  };
  constexpr double kWavelengthUm[3] = {0.680, 0.550, 0.440};
  const std::pair<double, double> airMassTable[] = {
      {90, 1.0}, {10, 5.5841}, {5, 10.3164}, {1, 26.2595}, {0, 38.0868}};
  for (const double t : {2.0, 3.0, 6.0})
    for (const auto& [elevationDeg, m] : airMassTable) {
      const Rgb dni = directNormalIrradiance(radians(elevationDeg), t);
      const double beta = 0.04608 * t - 0.04586;
      for (int c = 0; c < 3; ++c) {
        const double tauR = rayleigh(kWavelengthUm[c]);
        const double tauA = beta * std::pow(kWavelengthUm[c], -1.3);
        const double expected = m * (tauR + tauA);
        EXPECT_NEAR(-std::log(dni[c] / kSolarConstant), expected,
                    m * (5e-3 * (tauR + tauA) + 0.035 * tauR))
            << "T " << t << ", elevation " << elevationDeg << ", channel " << c;
      }
    }
}

// Sun below the horizon: the clear sky fades through twilight to dark, never NaN.
TEST(ClearSky, FadesOutBelowTheHorizon) {
  SkyParams p;
  p.sun_elevation = radians(-10);
  const Sky sky(p);
  const Rgb l = sky.radiance(0, radians(30));
  EXPECT_EQ(l.g, 0.0f);
  p.sun_elevation = radians(-3);
  EXPECT_GT(Sky(p).radiance(0, radians(30)).g, 0.0f);
}

TEST(SkyParams, RejectsBadValues) {
  SkyParams p;
  p.turbidity = 0.5;
  EXPECT_THROW(Sky{p}, InvalidInput);
  p.turbidity = 3;
  p.uniform_radiance = {-1, 0, 0};
  EXPECT_THROW(Sky{p}, InvalidInput);
  EXPECT_THROW(skyModelFromName("cloudy"), InvalidInput);
}

}  // namespace
}  // namespace terralux
