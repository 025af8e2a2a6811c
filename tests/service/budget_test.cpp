// Bounded cost (issue 15): tolerances below what the directions can give are clamped, so they
// share one plan and one geometry however many arrive.
#include <gtest/gtest.h>

#include <set>

#include "client.h"
#include "test_server.h"

namespace terralux::service {
namespace {

v1::LightmapTile tileAt(TestServer& s, double tolerance) {
  client::Client c(s.target());
  v1::GetLightmapRequest r;
  r.set_terrain("demo");
  r.mutable_tile()->set_x(1);
  r.mutable_tile()->set_y(2);
  *r.mutable_lighting() = lighting(250, 40);
  r.mutable_lighting()->set_horizon_tolerance_deg(tolerance);
  v1::LightmapTile out;
  const grpc::Status st = c.getLightmap(r, out);
  EXPECT_TRUE(st.ok()) << tolerance << ": " << st.error_message();
  return out;
}

// Below 0.025 degrees (the sweep's own error per direction) times the margin 1.15, no count
// of directions meets a tolerance on any tile (adaptive.h): each of these must be clamped.
// Alternated with ordinary requests, they cost one pilot per tile of the level and one
// 128-direction geometry, once.
TEST(Budget, TinyTolerancesShareOneClampedPlanAndGeometry) {
  TestServer s;
  const double tiny[] = {0.001, 0.002, 1e-6, 0.02, 0.0015, 0.028};
  const double floor = 0.025 * 1.15;
  auto round = [&](double t) {
    const v1::TileQuality fixed = tileAt(s, 0).quality();
    EXPECT_FALSE(fixed.adaptive());
    EXPECT_EQ(fixed.tolerance_clamped_deg(), 0);
    const v1::TileQuality ordinary = tileAt(s, 1.0).quality();
    EXPECT_EQ(ordinary.tolerance_clamped_deg(), 0);  // met: nothing clamped
    EXPECT_LT(ordinary.directions(), 128);
    return tileAt(s, t).quality();
  };
  const v1::TileQuality first = round(tiny[0]);
  const int geometries = s.cache.computations(), pilots = s.cache.pilots();
  EXPECT_LE(geometries, 3);  // 16 fixed, the 1-degree plan's, the clamped one
  EXPECT_EQ(pilots, s.terrain().tilesX(0) * s.terrain().tilesY(0));
  for (int pass = 0; pass < 2; ++pass)
    for (const double t : tiny) {
      const v1::TileQuality q = round(t);
      EXPECT_TRUE(q.adaptive());
      EXPECT_EQ(q.directions(), 128) << t;
      EXPECT_GE(q.tolerance_clamped_deg(), floor) << t;
      EXPECT_GT(q.tolerance_clamped_deg(), t);
      EXPECT_EQ(q.tolerance_clamped_deg(), first.tolerance_clamped_deg()) << t;
      EXPECT_EQ(q.estimate_deg(), first.estimate_deg()) << t;
    }
  EXPECT_EQ(s.cache.computations(), geometries);
  EXPECT_EQ(s.cache.pilots(), pilots);
}

}  // namespace
}  // namespace terralux::service
