// The sun's position against published values.
#include <gtest/gtest.h>

#include <ctime>

#include <cmath>

#include "geo/sun_position.h"

namespace terralux::geo {
namespace {

// NREL SPA (Reda and Andreas, "Solar Position Algorithm for Solar Radiation Applications",
// NREL/TP-560-34302), the example of its appendix A.5: 2003-10-17 12:30:30 at UTC-7,
// 39.742476 N, 105.1786 W, 1830.14 m, 820 mbar, 11 C, delta T 67 s:
// topocentric zenith 50.11162 deg, azimuth 194.34024 deg.
Observer golden() {
  Observer o;
  o.latitude_deg = 39.742476;
  o.longitude_deg = -105.1786;
  o.height_m = 1830.14;
  o.pressure_hpa = 820;
  o.temperature_c = 11;
  o.delta_t_s = 67;
  return o;
}

TEST(SunPosition, NrelSpaExampleWithinAThousandthOfADegree) {
  const SunPosition p = sunPosition(parseIso8601("2003-10-17T12:30:30-07:00"), golden());
  std::printf("SPA example: zenith %.5f (50.11162), azimuth %.5f (194.34024)\n", p.zenith_deg,
              p.azimuth_deg);
  EXPECT_NEAR(p.zenith_deg, 50.11162, 0.001);
  EXPECT_NEAR(p.azimuth_deg, 194.34024, 0.001);
}

// Sunrise and sunset against the U.S. Naval Observatory's almanac table (Astronomical
// Applications Department, "Sun rise/set table for one year", Cambridge MA, 42.383 N,
// 71.117 W, 2019, times at UTC-5, rounded to the minute), October 2019. Required: within
// 30 s, the table's rounding. (SPA's own rise/set for its example, an interpolation between three days, gives
// sunrise 06:12:43, which we match to 1 s, and sunset 17:20:19, 88 s after ours; the USNO
// table agrees with this computation to within its rounding on every date below.)
TEST(SunPosition, SunriseAndSunsetMatchTheUsnoAlmanac) {
  Observer cambridge;
  cambridge.latitude_deg = 42.383;
  cambridge.longitude_deg = -71.117;
  struct Day {
    int day;
    const char *rise, *set;
  };
  for (const Day& d : {Day{1, "05:41", "17:26"}, Day{12, "05:54", "17:08"},
                       Day{17, "05:59", "17:00"}, Day{18, "06:01", "16:58"},
                       Day{31, "06:16", "16:39"}}) {
    char noon[40], rise[40], set[40];
    std::snprintf(noon, sizeof noon, "2019-10-%02dT12:00:00-05:00", d.day);
    std::snprintf(rise, sizeof rise, "2019-10-%02dT%s:00-05:00", d.day, d.rise);
    std::snprintf(set, sizeof set, "2019-10-%02dT%s:00-05:00", d.day, d.set);
    const SunTimes t = sunriseSunset(parseIso8601(noon), cambridge);
    ASSERT_TRUE(t.sunrise && t.sunset) << d.day;
    EXPECT_NEAR(t.sunrise->unix_seconds, parseIso8601(rise).unix_seconds, 30) << "Oct " << d.day;
    EXPECT_NEAR(t.sunset->unix_seconds, parseIso8601(set).unix_seconds, 30) << "Oct " << d.day;
  }
  // And SPA's sunrise for its example.
  const SunTimes spa = sunriseSunset(parseIso8601("2003-10-17T12:30:30-07:00"), golden());
  ASSERT_TRUE(spa.sunrise);
  EXPECT_NEAR(spa.sunrise->unix_seconds, parseIso8601("2003-10-17T06:12:43-07:00").unix_seconds,
              60);
}

// Southern hemisphere at local noon: the sun stands in the north (Sydney, 21 June).
TEST(SunPosition, SouthernNoonSunIsInTheNorth) {
  Observer sydney;
  sydney.latitude_deg = -33.87;
  sydney.longitude_deg = 151.21;
  const SunPosition p = sunPosition(parseIso8601("2024-06-21T12:00:00+10:00"), sydney);
  EXPECT_TRUE(p.azimuth_deg < 20 || p.azimuth_deg > 340) << p.azimuth_deg;
  // Winter solstice noon: 90 - 33.87 - 23.44 = 32.7 degrees.
  EXPECT_NEAR(p.true_elevation_deg, 32.7, 0.5);
}

// Polar night has no sunrise; a sun below the horizon is reported, not refused.
TEST(SunPosition, PolarNightAndNegativeElevations) {
  Observer longyearbyen;
  longyearbyen.latitude_deg = 78.22;
  longyearbyen.longitude_deg = 15.65;
  const auto noon = parseIso8601("2024-12-21T11:00:00Z");
  EXPECT_LT(sunPosition(noon, longyearbyen).elevation_deg, -10);
  const SunTimes t = sunriseSunset(noon, longyearbyen);
  EXPECT_FALSE(t.sunrise);
  EXPECT_FALSE(t.sunset);
}

TEST(Iso8601, ParsesOffsetsAndRejectsWhatItCannotRead) {
  EXPECT_DOUBLE_EQ(parseIso8601("1970-01-01T00:00:00Z").unix_seconds, 0);
  EXPECT_DOUBLE_EQ(parseIso8601("1970-01-02T01:00+01:00").unix_seconds, 86400);
  EXPECT_EQ(formatIso8601(parseIso8601("2003-10-17T12:30:30-07:00")), "2003-10-17T19:30:30Z");
  EXPECT_THROW(parseIso8601("2003-10-17 12:30"), std::invalid_argument);
  EXPECT_THROW(parseIso8601("2003-10-17T12:30:30"), std::invalid_argument);  // no offset
  EXPECT_THROW(parseIso8601("2003-13-17T12:30:30Z"), std::invalid_argument);
  EXPECT_THROW(sunPosition(UtcTime{0}, Observer{.latitude_deg = 95}), std::invalid_argument);
  // Longitudes in [-180, 360) (sun_position.h): the edges taken, past them refused.
  EXPECT_NO_THROW(sunPosition(UtcTime{0}, Observer{.longitude_deg = -180}));
  EXPECT_NO_THROW(sunPosition(UtcTime{0}, Observer{.longitude_deg = 359.99}));
  EXPECT_THROW(sunPosition(UtcTime{0}, Observer{.longitude_deg = 360}), std::invalid_argument);
  EXPECT_THROW(sunPosition(UtcTime{0}, Observer{.longitude_deg = -180.01}), std::invalid_argument);
}

// Saemundsson's formula (Meeus, Astronomical Algorithms, 16.4) for the refraction at a true
// altitude h (degrees), in arcminutes, at 1010 hPa and 10 C, scaled for pressure and temperature
// as Meeus gives (P / 1010) (283 / (273 + T)): an independent model of what ERFA computes.
double saemundssonArcmin(double h, double pressureHpa, double temperatureC) {
  const double r = 1.02 / std::tan((h + 10.3 / (h + 5.11)) * M_PI / 180);
  return r * (pressureHpa / 1010.0) * (283.0 / (273.0 + temperatureC));
}

// The refraction ERFA applies (refracted less true elevation) at other pressures and
// temperatures, the sun 10 to 60 degrees up in both hemispheres: within 5 % and 0.03' of
// Saemundsson's (its simple temperature scaling is 4 % off ERFA's model at -30 C; a
// refraction that ignored the temperature would be 16 % off there); none at pressure 0.
TEST(SunPosition, RefractionFollowsPressureAndTemperature) {
  struct Place {
    double lat, lon;
    const char* time;
  };
  const Place places[] = {{46.5, 8.0, "2024-06-21T06:00:00Z"},   // morning in the Alps
                          {46.5, 8.0, "2024-06-21T09:00:00Z"},
                          {-33.87, 151.21, "2024-06-21T02:00:00Z"},  // Sydney, winter noon
                          {-33.87, 151.21, "2024-12-21T23:00:00Z"}};
  const double air[][2] = {{1013.25, 15}, {800, -10}, {1050, 35}, {500, 0}, {1013.25, -30}};
  int checked = 0;
  for (const Place& pl : places)
    for (const auto& [pressure, temperature] : air) {
      Observer o{.latitude_deg = pl.lat, .longitude_deg = pl.lon, .pressure_hpa = pressure,
                 .temperature_c = temperature};
      const SunPosition p = sunPosition(parseIso8601(pl.time), o);
      if (p.true_elevation_deg < 10 || p.true_elevation_deg > 60) continue;
      const double got = (p.elevation_deg - p.true_elevation_deg) * 60;
      const double want = saemundssonArcmin(p.true_elevation_deg, pressure, temperature);
      EXPECT_NEAR(got, want, 0.03 + 0.05 * want)
          << pl.time << " at " << pl.lat << ": " << pressure << " hPa, " << temperature
          << " C, elevation " << p.true_elevation_deg;
      ++checked;
    }
  EXPECT_GE(checked, 15);
  Observer vacuum{.latitude_deg = 46.5, .longitude_deg = 8.0, .pressure_hpa = 0};
  const SunPosition p = sunPosition(parseIso8601("2024-06-21T06:00:00Z"), vacuum);
  EXPECT_EQ(p.elevation_deg, p.true_elevation_deg);
}

// Both poles at both solstices: a day without night, a night without day, the sun's elevation
// the season's declination to a few tenths of a degree.
TEST(SunPosition, BothPolesHavePolarDayAndNight) {
  struct Case {
    double lat;
    const char* time;
    double elevation;  // +-23.44 at the solstices, the pole's latitude the sun's declination
  };
  for (const Case& c : {Case{89.99, "2024-06-21T00:00:00Z", 23.44}, Case{89.99, "2024-12-21T12:00:00Z", -23.44},
                        Case{-89.99, "2024-12-21T00:00:00Z", 23.44}, Case{-89.99, "2024-06-21T12:00:00Z", -23.44}}) {
    Observer o{.latitude_deg = c.lat, .longitude_deg = 0, .pressure_hpa = 0};
    for (int hour = 0; hour < 24; hour += 6) {
      const UtcTime t{parseIso8601(c.time).unix_seconds + hour * 3600.0};
      EXPECT_NEAR(sunPosition(t, o).elevation_deg, c.elevation, 0.3) << c.lat << " " << c.time << " +" << hour << " h";
    }
    const SunTimes times = sunriseSunset(parseIso8601(c.time), o);
    EXPECT_FALSE(times.sunrise) << c.lat << " " << c.time;
    EXPECT_FALSE(times.sunset) << c.lat << " " << c.time;
  }
}

// The UTC seconds of a civil time and offset from the C library's timegm, not the parser.
double utcSeconds(int y, int mo, int d, int h, int mi, double sec, int offsetMinutes) {
  std::tm tm{};
  tm.tm_year = y - 1900;
  tm.tm_mon = mo - 1;
  tm.tm_mday = d;
  tm.tm_hour = h;
  tm.tm_min = mi;
  return static_cast<double>(timegm(&tm)) + sec - offsetMinutes * 60.0;
}

// Every form the docs accept (Z or an offset of hours and minutes either side of UTC,
// seconds optional and fractional), each against timegm; and the near misses refused.
TEST(Iso8601, EveryDocumentedFormIsTheTimeTimegmGives) {
  struct Form {
    const char* text;
    int y, mo, d, h, mi;
    double sec;
    int offset;  // minutes east of UTC
  };
  const Form forms[] = {
      {"2024-06-21T10:00Z", 2024, 6, 21, 10, 0, 0, 0},
      {"2024-06-21T10:00:00z", 2024, 6, 21, 10, 0, 0, 0},
      {"2024-06-21T10:00:07.25Z", 2024, 6, 21, 10, 0, 7.25, 0},
      {"2024-06-21T15:30+05:30", 2024, 6, 21, 15, 30, 0, 330},     // India: minutes count
      {"2024-06-21T07:00:00-03:00", 2024, 6, 21, 7, 0, 0, -180},   // negative offset
      {"2024-06-21T07:00-03:30", 2024, 6, 21, 7, 0, 0, -210},      // Newfoundland: minutes too
      {"2024-06-21T12:45:00+05:45", 2024, 6, 21, 12, 45, 0, 345},  // Nepal
      {"2024-01-01T00:30+14:00", 2024, 1, 1, 0, 30, 0, 840},       // Kiribati: the day before in UTC
      {"2023-12-31T23:30:00-12:00", 2023, 12, 31, 23, 30, 0, -720},  // the next day in UTC
      {"2024-02-29T12:00:00+00:00", 2024, 2, 29, 12, 0, 0, 0},     // a leap day
      {"1999-12-31T23:59:59.5Z", 1999, 12, 31, 23, 59, 59.5, 0},
  };
  for (const Form& f : forms)
    EXPECT_DOUBLE_EQ(parseIso8601(f.text).unix_seconds,
                     utcSeconds(f.y, f.mo, f.d, f.h, f.mi, f.sec, f.offset))
        << f.text;
  // The Kiribati and Baker Island times are one UTC day apart either way.
  EXPECT_EQ(formatIso8601(parseIso8601("2024-01-01T00:30+14:00")), "2023-12-31T10:30:00Z");
  EXPECT_EQ(formatIso8601(parseIso8601("2023-12-31T23:30:00-12:00")), "2024-01-01T11:30:00Z");
  for (const char* bad : {"2024-06-21T10:00", "2024-06-21 10:00Z", "2023-02-29T12:00Z",
                          "2024-04-31T12:00Z", "2024-06-21T24:00Z", "2024-06-21T10:60Z",
                          "2024-06-21T10:00:nanZ", "2024-06-21T10:00:infZ", "2024-06-21T10:00+25:00",
                          "2024-06-21T10:00+05:60", "2024-06-21T10:00Zx", "2024-06-21T10:00+0530"})
    EXPECT_THROW(parseIso8601(bad), std::invalid_argument) << bad;
}

}  // namespace
}  // namespace terralux::geo
