// GetSkyTable (server/service/sky_table.cpp): the engine's sky table and sun, resampled, per
// state of a series; bad requests refused with the right code.
#include <gtest/gtest.h>

#include "client.h"
#include "engine/sky.h"
#include "engine/sun.h"
#include "test_server.h"

namespace terralux::service {
namespace {

v1::GetSkyTableRequest request(double az, double el) {
  v1::GetSkyTableRequest r;
  r.set_terrain("demo");
  r.mutable_lighting()->mutable_sun()->set_azimuth_deg(az);
  r.mutable_lighting()->mutable_sun()->set_elevation_deg(el);
  return r;
}

// At entry j (horizon j * 90 / (entries - 1) degrees) the sectors equal the engine's table
// at that horizon, and the sun's direct irradiance is the engine's.
TEST(SkyTable, EqualsTheEnginesTableAndSun) {
  TestServer s;
  client::Client c(s.target());
  v1::GetSkyTableRequest r = request(135, 30);
  r.set_entries(1024);  // the engine's own spacing: entry j is the engine's entry j
  v1::SkyTable t;
  ASSERT_TRUE(c.getSkyTable(r, t).ok());
  ASSERT_EQ(t.states_size(), 1);
  EXPECT_EQ(t.directions(), 16);
  EXPECT_EQ(t.interreflection(), v1::INTERREFLECTION_NEIGHBOURHOOD);
  SkyParams sky;
  sky.sun_azimuth = radians(135);
  sky.sun_elevation = radians(30);
  const SkySectorTable engine(Sky(sky), 16);
  const v1::SkyState& st = t.states(0);
  ASSERT_EQ(st.sectors_size(), 16 * 1024 * 6);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 1024; j += 31)
      for (int ch = 0; ch < 6; ++ch)
        ASSERT_FLOAT_EQ(st.sectors((k * 1024 + j) * 6 + ch), engine.entry(k, j)[ch]);
  const Rgb dni = directNormalIrradiance(radians(30), 3);
  for (int ch = 0; ch < 3; ++ch) EXPECT_FLOAT_EQ(st.direct_normal_irradiance(ch), dni[ch]);
}

// A turn of the sun in 4 steps: 5 states, azimuths 0, 90, 180, 270, 0.
TEST(SkyTable, ASeriesHasOneStatePerStep) {
  TestServer s;
  client::Client c(s.target());
  v1::GetSkyTableRequest r = request(0, 20);
  r.set_steps(4);
  r.set_azimuth_end_deg(360);
  v1::SkyTable t;
  ASSERT_TRUE(c.getSkyTable(r, t).ok());
  ASSERT_EQ(t.states_size(), 5);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(t.states(i).step(), i);
    EXPECT_NEAR(t.states(i).sun_azimuth_deg(), (90 * i) % 360, 1e-9);
    EXPECT_EQ(t.states(i).sectors_size(), 16 * 65 * 6);
  }
}

TEST(SkyTable, RefusesBadRequests) {
  TestServer s;
  client::Client c(s.target());
  v1::SkyTable t;
  v1::GetSkyTableRequest r = request(0, 20);
  r.set_terrain("nope");
  EXPECT_EQ(c.getSkyTable(r, t).error_code(), grpc::StatusCode::NOT_FOUND);
  r = request(0, 20);
  r.set_entries(1);
  EXPECT_EQ(c.getSkyTable(r, t).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  r = request(0, 20);
  r.set_steps(100000);
  EXPECT_EQ(c.getSkyTable(r, t).error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  r = request(0, 20);
  r.mutable_lighting()->clear_sun();
  r.mutable_lighting()->set_time("2024-06-21T12:00:00Z");  // the demo terrain has no CRS
  const grpc::Status st = c.getSkyTable(r, t);
  EXPECT_EQ(st.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_NE(st.error_message().find("no CRS"), std::string::npos) << st.error_message();
}

}  // namespace
}  // namespace terralux::service
