// Horizon methods on analytic scenes with closed forms. Each property runs for every method
// that claims full-distance exactness (reference and sweep); tolerances come from the
// discretisation and are stated with each test.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "scenes.h"

namespace terralux::test {
namespace {

TEST(HorizonScenes, FlatGroundSeesTheWholeSky) {
  const Heightfield flat(65, 65, 10, 10);
  HorizonOptions o;
  for (const auto& m : exactMethods()) {
    const auto h = horizonsAt(m, flat, 32, 32, o);
    for (float hk : h) EXPECT_NEAR(hk, 0.0, 1e-6) << m;
    EXPECT_NEAR(svfAt(m, flat, 32, 32, o), 1.0, 1e-6) << m;
  }
}

// Infinite plane of slope b: SVF = (1 + cos b) / 2. Sector discretisation at 16 directions
// is exact to 1e-5 (the clamp is the tangent plane itself); allow 0.002.
TEST(HorizonScenes, InclinedPlaneSkyViewFactor) {
  HorizonOptions o;
  for (double slopeDeg : {10.0, 30.0, 45.0}) {
    for (double upslopeDeg : {0.0, 33.7, 150.0}) {
      const Heightfield f = plane(121, 10, radians(slopeDeg), radians(upslopeDeg));
      for (const auto& m : exactMethods()) {
        EXPECT_NEAR(svfAt(m, f, 60, 60, o), (1 + std::cos(radians(slopeDeg))) / 2, 0.002)
            << m << " slope " << slopeDeg << " upslope " << upslopeDeg;
      }
    }
  }
}

// The plane's horizon is the plane itself upslope, and negative downslope.
TEST(HorizonScenes, InclinedPlaneHorizonIsSignedSlope) {
  const double b = radians(20), up = radians(60);
  const Heightfield f = plane(121, 10, b, up);
  HorizonOptions o;
  for (const auto& m : exactMethods()) {
    const auto h = horizonsAt(m, f, 60, 60, o);
    for (int k = 0; k < o.directions; ++k) {
      const double az = 2 * kPi * k / o.directions;
      EXPECT_NEAR(h[k], std::atan(std::tan(b) * std::cos(az - up)), 1e-4) << m << " k=" << k;
    }
  }
}

// Floor centre of a cylindrical pit, radius R, depth D: SVF = R^2 / (R^2 + D^2). The wall
// is a one-cell bilinear ramp, so the rim lies within a cell of R: with R = 80 cells the
// horizon is off by at most ~0.4 degrees, the SVF by < 0.007; allow 0.01.
TEST(HorizonScenes, CylindricalPitFloor) {
  const double cell = 5, radius = 80 * cell;
  for (double depth : {200.0, 400.0, 800.0}) {
    const Heightfield f = sampled(201, 201, cell, [&](double x, double y) {
      return std::hypot(x - 100 * cell, y + 100 * cell) >= radius ? depth : 0.0;
    });
    HorizonOptions o;
    for (const auto& m : exactMethods()) {
      EXPECT_NEAR(svfAt(m, f, 100, 100, o), radius * radius / (radius * radius + depth * depth),
                  0.01)
          << m << " depth " << depth;
    }
  }
}

// V valley with walls of slope a: SVF = cos a on the floor, cos^2 a anywhere on a wall (the
// opposite wall bounds the sky). The grid is finite, so the far wall's horizon from a point
// 2 cells up the wall falls short of a by < 0.4 degrees; allow 0.01.
TEST(HorizonScenes, VValley) {
  for (double aDeg : {20.0, 35.0}) {
    const double t = std::tan(radians(aDeg)), cell = 10;
    const int size = 601, mid = 300;
    const Heightfield f = sampled(size, size, cell, [&](double x, double) {
      return t * std::fabs(x - mid * cell);
    });
    HorizonOptions o;
    for (const auto& m : exactMethods()) {
      EXPECT_NEAR(svfAt(m, f, mid, mid, o), std::cos(radians(aDeg)), 0.01) << m << " floor";
      const double c = std::cos(radians(aDeg));
      EXPECT_NEAR(svfAt(m, f, mid + 2, mid, o), c * c, 0.01) << m << " wall";
      EXPECT_NEAR(svfAt(m, f, mid - 5, mid, o), c * c, 0.01) << m << " other wall";
    }
  }
}

// A 1000 m wall 5 km away over an earth of R = 6371 km (no refraction):
// atan((1000 - d^2 / 2R) / d) = 0.197017 rad. Allow 1e-3 rad.
TEST(HorizonScenes, CurvedEarthWall) {
  const double cell = 50;
  const Heightfield f = sampled(41, 161, cell, [&](double, double y) {
    return -y <= 50 * cell ? 1000.0 : 0.0;  // rows 0..50 (the north) are the wall
  });
  HorizonOptions o;
  o.curvature = true;
  o.refraction = 0;
  o.earth_radius = 6371000;
  for (const auto& m : exactMethods()) {
    const auto h = horizonsAt(m, f, 20, 150, o);
    EXPECT_NEAR(h[0], 0.197017, 1e-3) << m;
  }
  // Without curvature the wall stands higher: atan(1000 / 5000).
  o.curvature = false;
  for (const auto& m : exactMethods())
    EXPECT_NEAR(horizonsAt(m, f, 20, 150, o)[0], std::atan(0.2), 1e-4) << m;
}

// Curvature and refraction against a closed form computed here (R_eff = R / (1 - k), drop
// d^2 / 2 R_eff; docs/design.md), not from HorizonOptions: from 60 to 100 km north the slope of
// curvedEarthSlope lies at atan(0.01) exactly. Without curvature its far end shows,
// atan(0.01 + farD / 2 R_eff) (+6.8e-3 rad at k = 0). Wrong drops: none or doubled or with
// the wrong sign move the angle by >= 4.7e-3 rad; refraction ignored (R_eff = R) by
// k nearD / 2R = 6.1e-4 rad. Allow 3e-5 rad (measured: reference 3e-9, sweep 2.4e-6).
TEST(HorizonScenes, CurvatureAndRefractionOnADistantSlope) {
  const double earthR = 6371000, cell = 100, tanA = 0.01, nearD = 60e3, farD = 100e3;
  for (double k : {0.0, 0.13}) {
    const double rEff = earthR / (1 - k);
    const Heightfield f = curvedEarthSlope(5, cell, tanA, nearD, farD, rEff);
    HorizonOptions o;
    o.curvature = true;
    o.refraction = k;
    o.earth_radius = earthR;
    for (const auto& m : exactMethods())
      EXPECT_NEAR(horizonsAt(m, f, 2, f.height() - 1, o)[0], std::atan(tanA), 3e-5)
          << m << " k=" << k;
    o.curvature = false;
    for (const auto& m : exactMethods())
      EXPECT_NEAR(horizonsAt(m, f, 2, f.height() - 1, o)[0],
                  std::atan(tanA + farD / (2 * rEff)), 3e-5)
          << m << " k=" << k << " without curvature";
  }
}

// The number of consecutive shadowed texels (V < 1/2) north of a wall of height H with the
// sun from the south at elevation e, azimuth offset delta: H cot(e) cos(delta) / cell.
int shadowLength(const std::string& method, const Heightfield& f, int col, int wallRow,
                 int directions, double sunAz, double sunEl) {
  HorizonOptions o;
  o.directions = directions;
  InlineExecutor ex;
  HorizonField h(directions, f.width(), f.height());
  if (method == "reference") {
    for (int r = 0; r < f.height(); ++r)
      for (int k = 0; k < directions; ++k)
        h.plane(k)[f.index(col, r)] =
            static_cast<float>(referenceHorizon(f, col, r, h.azimuth(k), o));
  } else {
    h = makeHorizonMethod(method)->compute(f, o, ex);
  }
  const LightingGeometry g(f, std::move(h), ex);
  const auto v = sunVisibility(g, sunAz, sunEl, kSunAngularRadius, ex);
  int count = 0;
  for (int r = wallRow - 1; r >= 0 && v[f.index(col, r)] < 0.5f; --r) ++count;
  return count;
}

// Shadow edges within one cell. Between horizon directions the horizon is interpolated
// linearly; at 30 degrees off a direction of a 16-direction set that moves the edge of this
// shadow by ~3 cells, so that case uses 64 directions (edge error ~0.2 cell).
TEST(HorizonScenes, WallShadowLength) {
  const double cell = 10, height = 200;
  const int wallRow = 120;
  const Heightfield f = sampled(161, 181, cell, [&](double, double y) {
    return -y >= wallRow * cell ? height : 0.0;  // rows >= wallRow (the south) are the wall
  });
  struct Case {
    double delta, elevation;
    int directions;
  };
  for (const Case& c : {Case{0, 30, 16}, Case{22.5, 30, 16}, Case{0, 15, 16}, Case{30, 25, 64}}) {
    const double expected =
        height / std::tan(radians(c.elevation)) * std::cos(radians(c.delta)) / cell;
    for (const auto& m : exactMethods()) {
      const int got = shadowLength(m, f, 80, wallRow, c.directions, radians(180 + c.delta),
                                   radians(c.elevation));
      EXPECT_NEAR(got, expected, 1.0) << m << " delta " << c.delta << " e " << c.elevation;
    }
  }
}

// A cone of slope a is fully lit iff the sun's elevation is at least a (the far side's normal
// turns away below that). Texels within 5 cells of the apex and base are left out (the 3x3
// normal sees the kinks there); margins of 3 degrees cover the disc radius and normal error.
TEST(HorizonScenes, ConeFullyLitIffSunAboveSlope) {
  const double a = radians(30), cell = 10;
  const int size = 201, mid = 100;
  const double base = 90 * cell;
  const Heightfield f = sampled(size, size, cell, [&](double x, double y) {
    return std::tan(a) * std::max(0.0, base - std::hypot(x - mid * cell, y + mid * cell));
  });
  for (const auto& m : exactMethods()) {
    if (m == "reference") continue;  // the whole field is needed; sweep is checked against it
    InlineExecutor ex;
    HorizonOptions o;
    const LightingGeometry g(f, makeHorizonMethod(m)->compute(f, o, ex), ex);
    for (double offset : {3.0, -3.0}) {
      LightingParams p;
      p.sky = false;
      p.interreflection = InterreflectionMode::kNone;
      p.sun_azimuth = radians(200);
      p.sun_elevation = a + radians(offset);
      const Lightmap lm = relight(g, p, ex);
      int lit = 0, total = 0;
      for (int r = 0; r < size; ++r)
        for (int c = 0; c < size; ++c) {
          const double d = std::hypot(c - mid, r - mid);
          if (d < 5 || d > 85) continue;
          ++total;
          lit += lm.irradiance[f.index(c, r)].g > 0;
        }
      if (offset > 0)
        EXPECT_EQ(lit, total) << m;
      else
        EXPECT_LT(lit, total * 0.9) << m;
    }
  }
}

TEST(HorizonMethods, EveryMethodIsFiniteAndInRangeWithVoids) {
  Heightfield f = sampled(64, 48, 20, [](double x, double y) {
    return 300 * std::sin(x / 200) * std::cos(y / 150);
  });
  std::vector<float> heights(f.heights().begin(), f.heights().end());
  heights[f.index(10, 10)] = std::numeric_limits<float>::quiet_NaN();
  heights[f.index(11, 10)] = std::numeric_limits<float>::infinity();
  const Heightfield withVoids(64, 48, 20, 20, heights);
  InlineExecutor ex;
  for (const auto& name : horizonMethodNames()) {
    HorizonOptions o;
    const HorizonField h = makeHorizonMethod(name)->compute(withVoids, o, ex);
    for (int k = 0; k < h.directions(); ++k)
      for (std::size_t i = 0; i < h.texels(); ++i) {
        const float v = h.plane(k)[i];
        if (withVoids.voidMask()[i]) {
          EXPECT_TRUE(std::isnan(v)) << name;
        } else {
          ASSERT_TRUE(std::isfinite(v)) << name << " k=" << k << " i=" << i;
          EXPECT_GE(v, -kHalfPi - 1e-6) << name;
          EXPECT_LE(v, kHalfPi + 1e-6) << name;
        }
      }
  }
}

TEST(HorizonMethods, RejectsBadOptionsAndNames) {
  const Heightfield f(8, 8, 1, 1);
  InlineExecutor ex;
  HorizonOptions o;
  o.directions = 3;
  EXPECT_THROW(makeHorizonMethod("sweep")->compute(f, o, ex), InvalidInput);
  o.directions = 16;
  o.max_distance = -5;
  EXPECT_THROW(makeHorizonMethod("reference")->compute(f, o, ex), InvalidInput);
  // Every option at its documented edges (horizon.h): taken just inside, refused past them.
  struct Edge {
    const char* what;
    void (*set)(HorizonOptions&);
    bool taken;
  };
  const Edge edges[] = {
      {"4 directions", [](HorizonOptions& h) { h.directions = 4; }, true},
      {"refraction 0", [](HorizonOptions& h) { h.refraction = 0; }, true},
      {"refraction 0.99", [](HorizonOptions& h) { h.refraction = 0.99; }, true},
      {"refraction 1", [](HorizonOptions& h) { h.refraction = 1; }, false},
      {"refraction -0.01", [](HorizonOptions& h) { h.refraction = -0.01; }, false},
      {"earth radius infinite", [](HorizonOptions& h) { h.earth_radius = INFINITY; }, false},
      {"earth radius 0", [](HorizonOptions& h) { h.earth_radius = 0; }, false},
      {"reference step 1", [](HorizonOptions& h) { h.reference_step = 1; }, true},
      {"reference step 1.01", [](HorizonOptions& h) { h.reference_step = 1.01; }, false},
      {"reference step 0", [](HorizonOptions& h) { h.reference_step = 0; }, false},
      {"scan 1 cell", [](HorizonOptions& h) { h.scan_cells = 1; }, true},
      {"scan 0 cells", [](HorizonOptions& h) { h.scan_cells = 0; }, false},
      {"offset 2 pi", [](HorizonOptions& h) { h.azimuth_offset = 2 * kPi; }, true},
      {"offset -6.3", [](HorizonOptions& h) { h.azimuth_offset = -6.3; }, false},
      {"max distance NaN", [](HorizonOptions& h) { h.max_distance = NAN; }, false},
  };
  for (const Edge& e : edges) {
    HorizonOptions h;
    e.set(h);
    bool threw = false;
    try {
      h.validate();
    } catch (const InvalidInput&) {
      threw = true;
    }
    EXPECT_EQ(threw, !e.taken) << e.what;
  }
  try {
    makeHorizonMethod("raytrace");
    FAIL() << "unknown name accepted";
  } catch (const InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("sweep"), std::string::npos) << e.what();
  }
}

// The seed keeps its own 8 directions and sweeps the two along the sun's path in full.
TEST(HorizonMethods, SeedSweepsAlongTheSunPath) {
  // A tall ridge far to the east: only a full-distance direction sees it.
  const double cell = 10;
  const Heightfield f = sampled(301, 21, cell, [&](double x, double) {
    return x >= 280 * cell ? 2000.0 : 0.0;
  });
  InlineExecutor ex;
  HorizonOptions o;
  const HorizonField h = makeHorizonMethod("seed")->compute(f, o, ex);
  ASSERT_EQ(h.directions(), 8);
  const double expected = std::atan(2000.0 / (270 * cell));
  EXPECT_NEAR(h.at(2, 10, 10), expected, 1e-3);      // east: swept
  EXPECT_LT(h.at(1, 10, 10), expected - radians(5));  // north-east: scanned short
}

}  // namespace
}  // namespace terralux::test
