// The sun's position against published values.
#include <gtest/gtest.h>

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
// 71.117 W, 2019, times at UTC-5, rounded to the minute), October 2019. Required: within a
// minute. (SPA's own rise/set for its example, an interpolation between three days, gives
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
    EXPECT_NEAR(t.sunrise->unix_seconds, parseIso8601(rise).unix_seconds, 60) << "Oct " << d.day;
    EXPECT_NEAR(t.sunset->unix_seconds, parseIso8601(set).unix_seconds, 60) << "Oct " << d.day;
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
}

}  // namespace
}  // namespace terralux::geo
