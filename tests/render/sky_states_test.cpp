// SkyStates (client/render/sky_states.h): the state between two of a series is their linear
// mix at the position's place between them, azimuths unwrapped across north, the series
// clamped at its ends. Expected values are written from the table's numbers here.
#include <gtest/gtest.h>

#include <cmath>

#include "sky_states.h"

namespace terralux::render {
namespace {

// Three states of a turn of the sun across north: azimuths 350, 10, 30; each state's
// numbers its own (elevation 10 + 5 i, DNI 100 (i + 1), sector value s 1000 i + s).
v1::SkyTable turnAcrossNorth() {
  v1::SkyTable t;
  t.set_directions(2);
  t.set_entries(3);
  t.set_convergence_deg(1.5);
  t.set_sun_radius_deg(0.2666);
  const double azimuths[3] = {350, 10, 30};
  for (int i = 0; i < 3; ++i) {
    v1::SkyState& s = *t.add_states();
    s.set_step(i);
    s.set_sun_azimuth_deg(azimuths[i]);
    s.set_sun_elevation_deg(10 + 5 * i);
    for (int c = 0; c < 3; ++c) s.add_direct_normal_irradiance(100.0f * (i + 1) + c);
    for (int k = 0; k < 2 * 3 * 6; ++k) s.add_sectors(1000.0f * i + k);
  }
  return t;
}

TEST(SkyStates, BetweenTwoStatesIsTheirLinearMixAcrossNorth) {
  const SkyStates states(turnAcrossNorth());
  EXPECT_DOUBLE_EQ(states.first(), 350);
  EXPECT_DOUBLE_EQ(states.last(), 390);  // 30 unwrapped after 10 after 350
  constexpr double kDeg = M_PI / 180;
  // 360 is half way from 350 to 370 (10 unwrapped); 385 three quarters from 370 to 390.
  for (const auto& [position, i0, t] : {std::tuple{360.0, 0, 0.5}, std::tuple{385.0, 1, 0.75},
                                        std::tuple{352.5, 0, 0.125}}) {
    const RelightState s = states.at(position);
    const double azimuth = 350 + 20 * i0 + 20 * t;  // unwrapped, true
    EXPECT_NEAR(std::remainder(s.sun_azimuth / kDeg - (azimuth - 1.5), 360.0), 0, 1e-9)
        << position << ": the grid azimuth is the true one less the convergence";
    EXPECT_NEAR(s.sun_elevation / kDeg, 10 + 5 * (i0 + t), 1e-9) << position;
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(s.dni[c], 100.0 * (i0 + 1 + t) + c, 1e-3) << position;
    ASSERT_EQ(s.sectors.size(), 36u);
    for (int k = 0; k < 36; ++k) EXPECT_NEAR(s.sectors[k], 1000.0 * (i0 + t) + k, 1e-2) << position;
  }
  // Outside the series: its first and last states.
  EXPECT_NEAR(states.at(300).sun_elevation / kDeg, 10, 1e-9);
  EXPECT_NEAR(states.at(400).sun_elevation / kDeg, 20, 1e-9);
}

}  // namespace
}  // namespace terralux::render
