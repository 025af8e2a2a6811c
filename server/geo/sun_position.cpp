#include "geo/sun_position.h"

#include "common/iso8601.h"

#include <erfa.h>
#include <erfam.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace terralux::geo {

namespace {
constexpr double kDeg = ERFA_DD2R;

// UTC as ERFA's two-part quasi-JD.
void utcParts(UtcTime t, double& u1, double& u2) {
  const double days = std::floor(t.unix_seconds / 86400.0);
  u1 = 2440587.5 + days;
  u2 = (t.unix_seconds - days * 86400.0) / 86400.0;
}
}  // namespace

UtcTime parseIso8601(const std::string& s) { return {options::parseIso8601(s)}; }

std::string formatIso8601(UtcTime t) {
  double u1, u2;
  utcParts(t, u1, u2);
  int y, m, d, ihmsf[4];
  eraD2dtf("UTC", 0, u1, u2, &y, &m, &d, ihmsf);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02dZ", y, m, d, ihmsf[0], ihmsf[1],
                ihmsf[2]);
  return buf;
}

SunPosition sunPosition(UtcTime time, const Observer& o) {
  if (!(o.latitude_deg >= -90 && o.latitude_deg <= 90) ||
      !(o.longitude_deg >= -180 && o.longitude_deg < 360))
    throw std::invalid_argument("sun: latitude must be in [-90, 90] and longitude in [-180, 360)");
  if (!(o.pressure_hpa >= 0 && o.pressure_hpa < 2000) || !std::isfinite(o.temperature_c))
    throw std::invalid_argument("sun: pressure must be in [0, 2000) hPa");
  double u1, u2, tai1, tai2, tt1, tt2;
  utcParts(time, u1, u2);
  // UT1 is taken as UTC (they differ by under 0.9 s). TT is UT1 + delta T when delta T is
  // given (SPA's convention), else UTC + leap seconds + 32.184 s.
  const double ut1a = u1, ut1b = u2;
  if (std::isnan(o.delta_t_s)) {
    eraUtctai(u1, u2, &tai1, &tai2);
    eraTaitt(tai1, tai2, &tt1, &tt2);
  } else {
    tt1 = u1;
    tt2 = u2 + o.delta_t_s / ERFA_DAYSEC;
  }

  // Geocentric direction of the sun (BCRS = GCRS axes), aberrated by Earth's velocity.
  double pvh[2][3], pvb[2][3];
  eraEpv00(tt1, tt2, pvh, pvb);
  double sun[3] = {-pvh[0][0], -pvh[0][1], -pvh[0][2]};
  const double distanceAu = eraPm(sun);
  double dir[3], v[3], apparent[3];
  eraSxp(1.0 / distanceAu, sun, dir);
  eraSxp(ERFA_AULT / ERFA_DAYSEC, pvb[1], v);  // barycentric velocity of Earth, units of c
  eraAb(dir, v, distanceAu, std::sqrt(1 - eraPm(v) * eraPm(v)), apparent);

  // To the true equator and equinox of date, then to Earth-fixed axes by apparent sidereal
  // time (polar motion, under 0.5 arcsec, is left out).
  double rnpb[3][3], tod[3];
  eraPnm06a(tt1, tt2, rnpb);
  eraRxp(rnpb, apparent, tod);
  const double gast = eraGst06a(ut1a, ut1b, tt1, tt2);
  double sunFixed[3] = {std::cos(gast) * tod[0] + std::sin(gast) * tod[1],
                        -std::sin(gast) * tod[0] + std::cos(gast) * tod[1], tod[2]};
  eraSxp(distanceAu * ERFA_DAU, sunFixed, sunFixed);  // metres

  // Topocentric: from the observer on the WGS 84 ellipsoid, in local east-north-up.
  const double lat = o.latitude_deg * kDeg, lon = o.longitude_deg * kDeg;
  double obs[3];
  eraGd2gc(ERFA_WGS84, lon, lat, o.height_m, obs);
  const double t[3] = {sunFixed[0] - obs[0], sunFixed[1] - obs[1], sunFixed[2] - obs[2]};
  const double east = -std::sin(lon) * t[0] + std::cos(lon) * t[1];
  const double north = -std::sin(lat) * std::cos(lon) * t[0] -
                       std::sin(lat) * std::sin(lon) * t[1] + std::cos(lat) * t[2];
  const double up = std::cos(lat) * std::cos(lon) * t[0] + std::cos(lat) * std::sin(lon) * t[1] +
                    std::sin(lat) * t[2];
  const double zTrue = std::atan2(std::hypot(east, north), up);
  double z = zTrue;
  // Refraction, ERFA's model (A tan z + B tan^3 z of the observed zenith distance), solved by
  // iteration; faded out below the horizon where the model no longer holds.
  if (o.pressure_hpa > 0 && zTrue < 91 * kDeg) {
    double refa, refb;
    eraRefco(o.pressure_hpa, o.temperature_c, 0.0, 0.55, &refa, &refb);
    for (int i = 0; i < 4; ++i) {
      const double tz = std::tan(std::min(z, 87 * kDeg));
      z = zTrue - (refa * tz + refb * tz * tz * tz);
    }
  }
  SunPosition p;
  p.azimuth_deg = std::fmod(std::atan2(east, north) / kDeg + 360.0, 360.0);
  p.zenith_deg = z / kDeg;
  p.elevation_deg = 90.0 - p.zenith_deg;
  p.true_elevation_deg = 90.0 - zTrue / kDeg;
  return p;
}

SunTimes sunriseSunset(UtcTime time, const Observer& where) {
  constexpr double kHorizon = -0.8333;
  // The local solar day: mean solar midnight before `time` at this longitude.
  const double localOffset = where.longitude_deg / 15.0 * 3600.0;
  const double local = time.unix_seconds + localOffset;
  const double midnight = std::floor(local / 86400.0) * 86400.0 - localOffset;
  auto above = [&](double t) {
    return sunPosition({t}, where).true_elevation_deg - kHorizon;
  };
  SunTimes out;
  constexpr double kStep = 600;  // seconds; the sun cannot cross twice in 10 minutes
  double t0 = midnight, f0 = above(t0);
  for (double t1 = midnight + kStep; t1 <= midnight + 86400.0 + 1e-6; t1 += kStep) {
    const double f1 = above(t1);
    if ((f0 < 0) != (f1 < 0)) {
      double a = t0, b = t1, fa = f0;
      for (int i = 0; i < 40 && b - a > 0.05; ++i) {  // bisection to 0.05 s
        const double m = 0.5 * (a + b), fm = above(m);
        if ((fm < 0) == (fa < 0)) {
          a = m;
          fa = fm;
        } else {
          b = m;
        }
      }
      const UtcTime crossing{0.5 * (a + b)};
      if (f0 < 0 && !out.sunrise) out.sunrise = crossing;
      if (f0 >= 0 && !out.sunset) out.sunset = crossing;
    }
    t0 = t1;
    f0 = f1;
  }
  return out;
}

}  // namespace terralux::geo
