#include "sky_states.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "iso8601.h"

namespace terralux::render {

namespace {
constexpr double kDeg = M_PI / 180;
}

SkyStates::SkyStates(v1::SkyTable table) : table_(std::move(table)) {
  if (table_.states_size() == 0) throw std::runtime_error("the sky table has no states");
  const std::size_t sectors = static_cast<std::size_t>(table_.directions()) * table_.entries() * 6;
  double unwrapped = 0;
  for (int i = 0; i < table_.states_size(); ++i) {
    const v1::SkyState& s = table_.states(i);
    if (s.direct_normal_irradiance_size() != 3 ||
        (s.sectors_size() != 0 && static_cast<std::size_t>(s.sectors_size()) != sectors))
      throw std::runtime_error("the sky table's sizes do not agree with its directions");
    if (!s.time().empty()) {
      positions_.push_back(options::parseIso8601(s.time()));
      continue;
    }
    // Azimuths come wrapped to [0, 360); the series runs one way, so unwrap along it.
    const double az = s.sun_azimuth_deg();
    if (i == 0) unwrapped = az;
    else unwrapped += std::remainder(az - std::fmod(unwrapped, 360.0), 360.0);
    positions_.push_back(unwrapped);
  }
}

RelightState SkyStates::at(double position) const {
  const auto it = std::upper_bound(positions_.begin(), positions_.end(), position);
  const std::size_t i1 = std::min<std::size_t>(it - positions_.begin(), positions_.size() - 1);
  const std::size_t i0 = i1 == 0 ? 0 : i1 - 1;
  const double span = positions_[i1] - positions_[i0];
  const float t = span > 0 ? static_cast<float>(std::clamp((position - positions_[i0]) / span, 0.0, 1.0))
                           : 0.0f;
  const v1::SkyState &a = table_.states(static_cast<int>(i0)), &b = table_.states(static_cast<int>(i1));
  RelightState s;
  const double az = a.sun_azimuth_deg() +
                    t * std::remainder(b.sun_azimuth_deg() - a.sun_azimuth_deg(), 360.0);
  // The shader works in the grid's frame, as the horizons do.
  s.sun_azimuth = (az - table_.convergence_deg()) * kDeg;
  s.sun_elevation = (a.sun_elevation_deg() + t * (b.sun_elevation_deg() - a.sun_elevation_deg())) * kDeg;
  s.sun_radius = table_.sun_radius_deg() * kDeg;
  s.convergence = table_.convergence_deg() * kDeg;
  for (int c = 0; c < 3; ++c)
    s.dni[c] = a.direct_normal_irradiance(c) +
               t * (b.direct_normal_irradiance(c) - a.direct_normal_irradiance(c));
  s.entries = table_.entries();
  if (a.sectors_size() && b.sectors_size()) {
    s.sectors.resize(a.sectors_size());
    for (int i = 0; i < a.sectors_size(); ++i)
      s.sectors[i] = a.sectors(i) + t * (b.sectors(i) - a.sectors(i));
  }
  for (int c = 0; c < 3 && c < table_.albedo_size(); ++c) s.albedo[c] = table_.albedo(c);
  s.interreflection_radius = table_.interreflection_radius();
  return s;
}

}  // namespace terralux::render
