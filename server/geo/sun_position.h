// The sun's position for a UTC time and a place, from ERFA (IAU SOFA): Earth's ephemeris,
// aberration, IAU 2006/2000A precession-nutation, apparent sidereal time, topocentric
// parallax on WGS 84, and refraction for the given pressure and temperature.
// Accuracy: within 0.001 degrees of NREL SPA's published example (sun_position_test.cpp).
#pragma once

#include <limits>
#include <optional>
#include <string>

namespace terralux::geo {

// A UTC instant as seconds since 1970-01-01T00:00:00Z (leap seconds excluded, as POSIX).
struct UtcTime {
  double unix_seconds = 0;
};

// Parses ISO 8601: YYYY-MM-DDTHH:MM[:SS[.fff]] followed by Z or +HH:MM / -HH:MM (a time
// without an offset is refused). Throws std::invalid_argument naming the problem.
UtcTime parseIso8601(const std::string& text);
std::string formatIso8601(UtcTime t);  // "YYYY-MM-DDTHH:MM:SSZ"

struct Observer {
  double latitude_deg = 0;    // geodetic, [-90, 90]
  double longitude_deg = 0;   // east positive, [-180, 360)
  double height_m = 0;        // above the WGS 84 ellipsoid
  double pressure_hpa = 1013.25;  // 0 turns refraction off
  double temperature_c = 15;
  // TT - UT1 in seconds; NaN: TT from UTC and the leap seconds. UT1 is taken as UTC either
  // way (they differ by under 0.9 s: 0.004 degrees of the sun's hour angle).
  double delta_t_s = std::numeric_limits<double>::quiet_NaN();
};

struct SunPosition {
  double azimuth_deg;        // clockwise from true north, [0, 360)
  double zenith_deg;         // topocentric, refracted
  double elevation_deg;      // 90 - zenith
  double true_elevation_deg;  // without refraction
};

// Throws std::invalid_argument for a place out of range.
SunPosition sunPosition(UtcTime time, const Observer& where);

// Sunrise and sunset (the centre of the sun at -0.8333 degrees true elevation: refraction
// and semi-diameter, the almanac convention) on the local solar day that contains `time`.
// Empty in polar day or night.
struct SunTimes {
  std::optional<UtcTime> sunrise, sunset;
};
SunTimes sunriseSunset(UtcTime time, const Observer& where);

}  // namespace terralux::geo
