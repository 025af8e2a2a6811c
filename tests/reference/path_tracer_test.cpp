// The reference renderer against closed forms (docs/design.md, "How we know it is right"), before
// bench/speed_accuracy uses it as the truth. Noise bounds: a fraction p estimated from N
// stratified samples is within 3 sqrt(p (1 - p) / N) of its expectation with 99.7 % odds even
// unstratified; stratification only tightens that. Every texel's samples are deterministic.
#include "reference/path_tracer.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/scenes.h"
#include "engine/sky.h"
#include "engine/sun.h"

namespace terralux::reference {
namespace {

using test::sampled;

// Sky only: uniform radiance 1 / pi, so that the irradiance is the sky view factor.
LightingParams skyViewOnly() {
  LightingParams p;
  p.sun = false;
  p.sky_params.model = SkyModelKind::kUniform;
  const float l = static_cast<float>(1 / kPi);
  p.sky_params.uniform_radiance = {l, l, l};
  return p;
}

PathTracerOptions samples(int sky, int bounces = 0) {
  PathTracerOptions o;
  o.sky_samples = sky;
  o.sun_samples = 4096;
  o.bounces = bounces;
  return o;
}

double threeSigma(double p, int n) { return 3 * std::sqrt(p * (1 - p) / n); }

TEST(PathTracer, FlatGroundSeesTheWholeSkyAndTheSunByItsCosine) {
  const Heightfield flat(9, 9, 10, 10);
  EXPECT_NEAR(PathTracer(flat, skyViewOnly(), samples(1024)).irradiance(4, 4).g, 1.0, 1e-6);
  LightingParams p;
  p.sky = false;
  p.sun_azimuth = radians(200);
  p.sun_elevation = radians(30);
  const double dni = directNormalIrradiance(p.sun_elevation, p.sky_params.turbidity).g;
  // The mean of n . w over the disc is sin(e) cos(r)-ish: 2e-5 relative at r = 0.27 degrees.
  EXPECT_NEAR(PathTracer(flat, p, samples(16)).irradiance(4, 4).g / (dni * 0.5), 1.0, 1e-4);
}

TEST(PathTracer, InclinedPlaneSeesHalfItsDownslopeAsGround) {
  // Slope b rising to the north: (1 + cos b) / 2 of the cosine-weighted view is sky; the rest
  // lies below the horizontal (distant ground, no sky).
  const double b = radians(30);
  const Heightfield plane = sampled(9, 9, 10, [&](double, double y) { return std::tan(b) * y; });
  const int n = 4096;
  const double svf = (1 + std::cos(b)) / 2;
  EXPECT_NEAR(PathTracer(plane, skyViewOnly(), samples(n)).irradiance(4, 4).g, svf,
              threeSigma(svf, n));
}

TEST(PathTracer, VValleyFloorSeesCosA) {
  // Walls of slope a either side of a crease running north-south along column 20: from the
  // crease every azimuth's horizon is atan(tan a |sin phi|) at any distance, so a finite grid
  // is the infinite valley, and the floor's sky view factor is cos a.
  const double a = radians(35);
  const Heightfield v =
      sampled(41, 41, 10, [&](double x, double) { return std::tan(a) * std::fabs(x - 200); });
  const int n = 4096;
  EXPECT_NEAR(PathTracer(v, skyViewOnly(), samples(n)).irradiance(20, 20).g, std::cos(a),
              threeSigma(std::cos(a), n));
}

TEST(PathTracer, PitFloorSeesRSquaredOverRSquaredPlusDSquared) {
  // A cylindrical pit of radius R and depth D (cells of 1 m): the bilinear wall rises between
  // the last sample inside and the first outside, so the rim lies within sqrt(2) of R and the
  // floor centre's sky view factor within that of R^2 / (R^2 + D^2) = 0.5.
  const double R = 60, D = 60;
  const Heightfield pit = sampled(161, 161, 1, [&](double x, double y) {
    return std::hypot(x - 80, y + 80) < R ? -D : 0.0;
  });
  auto svf = [&](double r) { return r * r / (r * r + D * D); };
  const int n = 4096;
  const double got = PathTracer(pit, skyViewOnly(), samples(n)).irradiance(80, 80).g;
  EXPECT_GT(got, svf(R - std::sqrt(2.0)) - threeSigma(0.5, n));
  EXPECT_LT(got, svf(R + std::sqrt(2.0)) + threeSigma(0.5, n));
  EXPECT_NEAR(got, svf(R), 0.02);
}

TEST(PathTracer, SunDiscBehindAWallShowsTheAreaAboveItsEdge) {
  // A wall 100 m high whose near top edge runs east-west 100 m south of the receiver: from
  // the receiver the edge stands at 45 degrees. A sun due south at 45 degrees is half hidden;
  // r / 2 above or below it, the disc shows 1/2 +- (x sqrt(1 - x^2) + asin x) / pi, x = 1/2.
  const Heightfield wall =
      sampled(41, 41, 10, [&](double, double y) { return y <= -200 ? 100.0 : 0.0; });
  LightingParams p;
  p.sky = false;
  p.sun_azimuth = kPi;
  const double r = p.sun_radius, edge = radians(45);
  const double x = 0.5, part = (x * std::sqrt(1 - x * x) + std::asin(x)) / kPi;
  // 4096 stratified points: only the ~128 strata the edge crosses are random (sigma ~ 1.4e-3).
  for (const auto& [offset, expected] :
       {std::pair{0.0, 0.5}, std::pair{r / 2, 0.5 + part}, std::pair{-r / 2, 0.5 - part}}) {
    p.sun_elevation = edge + offset;
    const PathTracer t(wall, p, samples(16));
    EXPECT_NEAR(t.sunVisibility(20, 10), expected, 0.01) << "offset " << offset;
  }
  p.sun_elevation = edge;
  const double dni = directNormalIrradiance(edge, p.sky_params.turbidity).g;
  EXPECT_NEAR(PathTracer(wall, p, samples(16)).irradiance(20, 10).g / (dni * std::sin(edge)),
              0.5, 0.01);
}

// The integrator, not the sky model: the tracer samples the engine's skies as the sector
// table integrates them (CIE overcast also against its closed form). The clear sky itself is
// checked against Preetham's published values in ClearSky.* (tests/engine/sky_test.cpp).
TEST(PathTracer, SkiesAreTheEnginesOwnDistributions) {
  const Heightfield flat(9, 9, 10, 10);
  // CIE overcast L = Lz (1 + 2 sin e) / 3 on open flat ground: 7 pi Lz / 9.
  LightingParams p = skyViewOnly();
  p.sky_params.model = SkyModelKind::kOvercast;
  p.sky_params.overcast_zenith_radiance = 40;
  EXPECT_NEAR(PathTracer(flat, p, samples(1024)).irradiance(4, 4).g / (7 * kPi * 40 / 9), 1.0,
              5e-3);
  // On a plane of slope 40 degrees facing south (it sees the sky above its tangent plane and
  // the horizontal), both skies against the engine's sector table at 64 directions with the
  // plane's own effective horizons max(t_k, 0), per channel within 1 % (the Preetham
  // circumsolar peak is the noisy part). A tilted receiver tells the sky's azimuth and
  // elevation apart, which open flat ground cannot.
  const double b = radians(40);
  const Heightfield plane = sampled(9, 9, 10, [&](double, double y) { return std::tan(b) * y; });
  const Vec3 n{0, static_cast<float>(-std::sin(b)), static_cast<float>(std::cos(b))};
  const int d = 64;
  std::vector<float> effective(d);
  for (int k = 0; k < d; ++k) {
    const double a = n.y * std::cos(2 * kPi * k / d);
    effective[k] = static_cast<float>(std::max(std::atan(-a / n.z), 0.0));
  }
  p.sun_azimuth = radians(150);
  p.sun_elevation = radians(30);
  for (SkyModelKind model : {SkyModelKind::kOvercast, SkyModelKind::kClear}) {
    p.sky_params.model = model;
    SkyParams s = p.sky_params;
    s.sun_azimuth = p.sun_azimuth;
    s.sun_elevation = p.sun_elevation;
    const Rgb engine = SkySectorTable(Sky(s), d).irradiance(n, effective, 1);
    const Rgb traced = PathTracer(plane, p, samples(4096)).irradiance(4, 4);
    for (int c = 0; c < 3; ++c)
      EXPECT_NEAR(traced[c] / engine[c], 1.0, 0.01) << skyModelName(model) << " channel " << c;
  }
}

TEST(PathTracer, InterreflectionWeighsTheGroundByItsAlbedo) {
  // The inclined plane again, albedo rho: the downslope (1 - cos b) / 2 sees distant open
  // ground of radiance rho L (open ground under a uniform sky L has E = pi L).
  const double b = radians(30);
  const Heightfield plane = sampled(9, 9, 10, [&](double, double y) { return std::tan(b) * y; });
  LightingParams p = skyViewOnly();
  p.albedo = {0.5f, 0.5f, 0.5f};
  const int n = 4096;
  const double sky = (1 + std::cos(b)) / 2, expected = sky + 0.5 * (1 - sky);
  EXPECT_NEAR(PathTracer(plane, p, samples(n, 2)).irradiance(4, 4).g, expected,
              0.5 * threeSigma(sky, n));
}

TEST(PathTracer, WhiteFurnaceKeepsEveryPath) {
  // Albedo 1 under a uniform sky L, open ground of radiance L: every path ends on radiance L
  // whatever the geometry, so a pit floor (half its view is wall) and a wall point receive
  // pi L exactly, once enough bounces are followed (a path outlives 40 bounces in a pit whose
  // floor sees half sky with odds far below 1e-6). Checks the recursion loses no ray.
  const Heightfield pit = sampled(61, 61, 1, [&](double x, double y) {
    return std::hypot(x - 30, y + 30) < 20 ? -20.0 : 0.0;
  });
  LightingParams p = skyViewOnly();
  p.albedo = {1, 1, 1};
  const PathTracer t(pit, p, samples(256, 40));
  EXPECT_NEAR(t.irradiance(30, 30).g, 1.0, 1e-3);
  EXPECT_NEAR(t.irradiance(30, 11).g, 1.0, 1e-3);
}

}  // namespace
}  // namespace terralux::reference
