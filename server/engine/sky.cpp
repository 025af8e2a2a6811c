#include "engine/sky.h"

#include <array>
#include <cmath>

#include "engine/heightfield.h"

namespace terralux {

SkyModelKind skyModelFromName(std::string_view name) {
  if (name == "uniform") return SkyModelKind::kUniform;
  if (name == "overcast") return SkyModelKind::kOvercast;
  if (name == "clear") return SkyModelKind::kClear;
  throw InvalidInput("unknown sky model '" + std::string(name) +
                     "' (known: uniform, overcast, clear)");
}

std::string_view skyModelName(SkyModelKind kind) {
  switch (kind) {
    case SkyModelKind::kUniform: return "uniform";
    case SkyModelKind::kOvercast: return "overcast";
    case SkyModelKind::kClear: return "clear";
  }
  return "?";
}

void SkyParams::validate() const {
  for (int c = 0; c < 3; ++c)
    if (!(std::isfinite(uniform_radiance[c]) && uniform_radiance[c] >= 0))
      throw InvalidInput("sky: uniform radiance must be finite and >= 0");
  if (!(std::isfinite(overcast_zenith_radiance) && overcast_zenith_radiance >= 0))
    throw InvalidInput("sky: overcast zenith radiance must be finite and >= 0");
  if (!(turbidity >= 1.7 && turbidity <= 10))
    throw InvalidInput("sky: turbidity must be in [1.7, 10], got " + std::to_string(turbidity));
  if (!std::isfinite(sun_azimuth) || !(sun_elevation >= -kHalfPi && sun_elevation <= kHalfPi))
    throw InvalidInput("sky: sun elevation must be in [-90, 90] degrees");
}

namespace {
// Luminous efficacy of daylight (lm/W) to turn Preetham's luminance into radiance.
constexpr double kDaylightEfficacy = 120.0;

// Perez et al.'s distribution: (1 + a exp(b / cos theta)) (1 + c exp(d gamma) + e cos^2 gamma),
// its first factor passed in (it depends on the elevation alone).
double perezFirst(const double c[5], double theta) {
  const double cosTheta = std::max(std::cos(theta), 1e-3);
  return 1 + c[0] * std::exp(c[1] / cosTheta);
}
double perez(const double c[5], double first, double gamma, double cosGamma) {
  return first * (1 + c[2] * std::exp(c[3] * gamma) + c[4] * cosGamma * cosGamma);
}
}  // namespace

Sky::Sky(const SkyParams& p) : params_(p) {
  p.validate();
  if (p.model != SkyModelKind::kClear) return;
  const double t = p.turbidity;
  // Preetham, Shirley and Smits 1999, appendix A.2. The shape uses the sun at or above the
  // horizon; below it the sky fades out over civil twilight (6 degrees).
  thetaSun_ = std::min(kHalfPi - p.sun_elevation, kHalfPi);
  twilight_ = std::clamp((p.sun_elevation + radians(6.0)) / radians(6.0), 0.0, 1.0);
  const double ts = thetaSun_, ts2 = ts * ts, ts3 = ts2 * ts, t2 = t * t;
  const double chi = (4.0 / 9.0 - t / 120.0) * (kPi - 2 * ts);
  zenith_[0] = std::max(0.0, (4.0453 * t - 4.9710) * std::tan(chi) - 0.2155 * t + 2.4192);
  zenith_[1] = t2 * (0.00166 * ts3 - 0.00375 * ts2 + 0.00209 * ts) +
               t * (-0.02903 * ts3 + 0.06377 * ts2 - 0.03202 * ts + 0.00394) +
               (0.11693 * ts3 - 0.21196 * ts2 + 0.06052 * ts + 0.25886);
  zenith_[2] = t2 * (0.00275 * ts3 - 0.00610 * ts2 + 0.00317 * ts) +
               t * (-0.04214 * ts3 + 0.08970 * ts2 - 0.04153 * ts + 0.00516) +
               (0.15346 * ts3 - 0.26756 * ts2 + 0.06670 * ts + 0.26688);
  const double c[3][5] = {
      {0.1787 * t - 1.4630, -0.3554 * t + 0.4275, -0.0227 * t + 5.3251, 0.1206 * t - 2.5771,
       -0.0670 * t + 0.3703},
      {-0.0193 * t - 0.2592, -0.0665 * t + 0.0008, -0.0004 * t + 0.2125, -0.0641 * t - 0.8989,
       -0.0033 * t + 0.0452},
      {-0.0167 * t - 0.2608, -0.0950 * t + 0.0092, -0.0079 * t + 0.2102, -0.0441 * t - 1.6537,
       -0.0109 * t + 0.0529}};
  sunDirection_ = directionFromAngles(p.sun_azimuth, kHalfPi - thetaSun_);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 5; ++j) coeff_[i][j] = c[i][j];
    perezAtZenith_[i] = perez(coeff_[i], perezFirst(coeff_[i], 0.0), ts, std::cos(ts));
  }
}

Rgb Sky::radiance(double azimuth, double elevation) const {
  return radiance(std::sin(azimuth), std::cos(azimuth), at(elevation));
}

Sky::Elevation Sky::at(double elevation) const {
  Elevation e;
  e.sinRaw = std::sin(elevation);
  const double clamped = std::max(elevation, 0.0);
  e.cosE = std::cos(clamped);
  e.sinE = std::sin(clamped);
  if (params_.model == SkyModelKind::kClear)
    for (int i = 0; i < 3; ++i) e.perezTheta[i] = perezFirst(coeff_[i], kHalfPi - clamped);
  return e;
}

Rgb Sky::radiance(double sinAzimuth, double cosAzimuth, const Elevation& e) const {
  switch (params_.model) {
    case SkyModelKind::kUniform: return params_.uniform_radiance;
    case SkyModelKind::kOvercast: {
      const float l = static_cast<float>(params_.overcast_zenith_radiance * (1 + 2 * e.sinRaw) / 3);
      return {l, l, l};
    }
    case SkyModelKind::kClear: break;
  }
  // directionFromAngles(azimuth, max(elevation, 0)), from the sines and cosines
  const Vec3 view = {static_cast<float>(sinAzimuth * e.cosE), static_cast<float>(cosAzimuth * e.cosE),
                     static_cast<float>(e.sinE)};
  const double gamma = std::acos(std::clamp(static_cast<double>(dot(view, sunDirection_)), -1.0, 1.0));
  const double cosGamma = std::cos(gamma);
  double v[3];
  for (int i = 0; i < 3; ++i)
    v[i] = zenith_[i] * perez(coeff_[i], e.perezTheta[i], gamma, cosGamma) / perezAtZenith_[i];
  const double Y = std::max(0.0, v[0]) * 1000.0 * twilight_;  // kcd/m^2 -> cd/m^2
  const double x = v[1], y = std::max(v[2], 1e-6);
  const double X = x * Y / y, Z = (1 - x - y) * Y / y;
  // CIE XYZ -> linear sRGB (D65), then luminance -> radiance.
  const double k = 1.0 / kDaylightEfficacy;
  Rgb out;
  out.r = static_cast<float>(std::max(0.0, (3.2406 * X - 1.5372 * Y - 0.4986 * Z) * k));
  out.g = static_cast<float>(std::max(0.0, (-0.9689 * X + 1.8758 * Y + 0.0415 * Z) * k));
  out.b = static_cast<float>(std::max(0.0, (0.0557 * X - 0.2040 * Y + 1.0570 * Z) * k));
  return out;
}

SkySectorTable::SkySectorTable(const Sky& sky, int directions, Executor* executor,
                               double offset)
    : directions_(directions), table_(static_cast<std::size_t>(directions) * kEntries),
      sinAz_(directions), cosAz_(directions) {
  if (directions < 4) throw InvalidInput("sky: at least 4 directions are needed");
  const double width = 2 * kPi / directions;
  // The running integrals from the zenith down are smooth in h, so the sky is integrated at
  // kNodes elevations (midpoint rule, kAz azimuths across the sector) and the table entries
  // in between are interpolated linearly (error ~1e-6 of the sector's irradiance). The
  // terms of each elevation and of each azimuth are computed once (the same values).
  constexpr int kNodes = 256;
  const bool varies = sky.params().model == SkyModelKind::kClear;
  const int kAz = varies ? 4 : 1;
  const double de = kHalfPi / kNodes;
  std::vector<double> cosE(kNodes), sinE(kNodes);
  for (int j = 0; j < kNodes; ++j) {
    cosE[j] = std::cos((j + 0.5) * de);
    sinE[j] = std::sin((j + 0.5) * de);
  }
  std::vector<Sky::Elevation> nodes(kNodes);
  for (int j = 0; j < kNodes; ++j) nodes[j] = sky.at((j + 0.5) * de);
  auto sector = [&](int k) {
    // cumulative[j]: F and G from the zenith down to elevation j * de.
    std::vector<std::array<double, 6>> cumulative(kNodes + 1);
    const double centre = offset + width * k;
    sinAz_[k] = static_cast<float>(std::sin(centre));
    cosAz_[k] = static_cast<float>(std::cos(centre));
    cumulative[kNodes] = {0, 0, 0, 0, 0, 0};
    double sinA[4], cosA[4];  // kAz <= 4
    for (int a = 0; a < kAz; ++a) {
      const double az = centre - width / 2 + (a + 0.5) * width / kAz;
      sinA[a] = std::sin(az);
      cosA[a] = std::cos(az);
    }
    for (int j = kNodes - 1; j >= 0; --j) {
      std::array<double, 6> acc = cumulative[j + 1];
      for (int a = 0; a < kAz; ++a) {
        const Rgb l = sky.radiance(sinA[a], cosA[a], nodes[j]);
        const double w = de * width / kAz;
        for (int c = 0; c < 3; ++c) {
          acc[c] += l[c] * cosE[j] * cosE[j] * w;
          acc[3 + c] += l[c] * sinE[j] * cosE[j] * w;
        }
      }
      cumulative[j] = acc;
    }
    for (int j = 0; j < kEntries; ++j) {
      const double u = j * static_cast<double>(kNodes) / (kEntries - 1);
      const int j0 = std::min(static_cast<int>(u), kNodes - 1);
      const double t = u - j0;
      Entry& row = table_[k * kEntries + j];
      for (int c = 0; c < 6; ++c)
        row[c] = static_cast<float>(cumulative[j0][c] + t * (cumulative[j0 + 1][c] - cumulative[j0][c]));
      row[6] = row[7] = 0;
    }
  };
  InlineExecutor inline_;
  (executor ? *executor : static_cast<Executor&>(inline_))
      .parallelFor(static_cast<std::size_t>(directions), [&](std::size_t k0, std::size_t k1) {
        for (std::size_t k = k0; k < k1; ++k) sector(static_cast<int>(k));
      });
}

TERRALUX_AVX2_CLONES
Rgb SkySectorTable::irradiance(const Vec3& n, const std::uint16_t* index) const {
  // Lanes 0-2 weigh F by a_k, lanes 3-5 weigh G by n_z: one multiply-add per sector.
  const Entry onlyF = {1, 1, 1, 0, 0, 0, 0, 0};
  const Entry nz = {0, 0, 0, n.z, n.z, n.z, 0, 0};
  Entry acc = {0, 0, 0, 0, 0, 0, 0, 0};
  const Entry* table = table_.data();
  for (int k = 0; k < directions_; ++k) {
    const float a = n.x * sinAz_[k] + n.y * cosAz_[k];
    acc += table[k * kEntries + index[k]] * (a * onlyF + nz);
  }
  return {std::max(acc[0] + acc[3], 0.0f), std::max(acc[1] + acc[4], 0.0f),
          std::max(acc[2] + acc[5], 0.0f)};
}

Rgb SkySectorTable::irradiance(const Vec3& n, std::span<const float> effective,
                               std::size_t stride) const {
  std::vector<std::uint16_t> index(directions_);
  for (int k = 0; k < directions_; ++k) index[k] = horizonIndex(effective[k * stride]);
  return irradiance(n, index.data());
}

float skyViewFactor(const Vec3& n, std::span<const float> effective, std::size_t stride,
                    int directions) {
  const double width = 2 * kPi / directions;
  double sum = 0;
  for (int k = 0; k < directions; ++k) {
    const double az = width * k;
    sum += skyViewSector(n.x * std::sin(az) + n.y * std::cos(az), n.z, effective[k * stride]);
  }
  return skyViewFromSectors(sum, directions);
}

}  // namespace terralux
