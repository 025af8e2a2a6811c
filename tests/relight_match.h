// relight (the one-pass fast path) against relightReference (the computation before it), on
// any lighting geometry: every sky model and interreflection form, and the switches.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/lightmap.h"
#include "engine/relight_reference.h"

namespace terralux::test {

// The stated bound: every value within kRelightRelativeBound of the reference, relative to
// the larger of the value and 1 % of the reference's mean (a deep shadow with the sky off is
// not a division by zero). Measured: 5.0e-7 at most (relight_test, relight_real_dem_test).
inline constexpr double kRelightRelativeBound = 1e-5;

// The largest relative difference, as the bound above measures it; voids must be NaN in both.
inline double relightDifference(const Lightmap& fast, const Lightmap& reference) {
  EXPECT_EQ(fast.irradiance.size(), reference.irradiance.size());
  double mean = 0;
  std::size_t valid = 0;
  for (const Rgb& e : reference.irradiance)
    for (int c = 0; c < 3; ++c)
      if (std::isfinite(e[c])) mean += e[c], ++valid;
  mean /= std::max<std::size_t>(valid, 1);
  double worst = 0;
  for (std::size_t i = 0; i < reference.irradiance.size(); ++i)
    for (int c = 0; c < 3; ++c) {
      const double r = reference.irradiance[i][c], f = fast.irradiance[i][c];
      if (std::isnan(r)) {
        EXPECT_TRUE(std::isnan(f)) << "texel " << i << " is a void";
        continue;
      }
      worst = std::max(worst, std::fabs(f - r) / std::max(std::fabs(r), 0.01 * mean));
    }
  return worst;
}

// Each sky model with each interreflection form, then the switches and the tolerance's path,
// on `executor` (several threads: bands of rows) against the reference on one thread.
inline void expectRelightMatchesReference(const LightingGeometry& g, Executor& executor,
                                          double sunAzimuthDeg, double sunElevationDeg) {
  struct Case {
    std::string name;
    LightingParams p;
  };
  std::vector<Case> cases;
  LightingParams base;
  base.sun_azimuth = radians(sunAzimuthDeg);
  base.sun_elevation = radians(sunElevationDeg);
  for (SkyModelKind sky : {SkyModelKind::kClear, SkyModelKind::kOvercast, SkyModelKind::kUniform})
    for (InterreflectionMode ir : {InterreflectionMode::kNone, InterreflectionMode::kNeighbourhood,
                                   InterreflectionMode::kLocal}) {
      LightingParams p = base;
      p.sky_params.model = sky;
      p.interreflection = ir;
      cases.push_back({std::string(skyModelName(sky)) + "/" + std::string(interreflectionName(ir)), p});
    }
  auto variant = [&](const std::string& name, auto change) {
    LightingParams p = base;
    change(p);
    cases.push_back({name, p});
  };
  variant("normal table", [](LightingParams& p) { p.normal_table = true; });
  variant("shadows off", [](LightingParams& p) { p.shadows = false; });
  variant("sun off", [](LightingParams& p) { p.sun = false; });
  variant("sky off", [](LightingParams& p) { p.sky = false; });
  variant("radius 3", [](LightingParams& p) { p.interreflection_radius = 3; });
  variant("radius over the size", [&](LightingParams& p) {
    p.interreflection_radius = std::max(g.width, g.height) + 5;
  });
  variant("tolerance", [](LightingParams& p) { p.interreflection_tolerance = 1e-6; });
  // Any plane of the right size will do as the sun's own horizon: both must read that one.
  variant("the sun's own horizon", [&](LightingParams& p) {
    p.sun_horizon = g.horizons.plane(g.directions / 2);
  });
  InlineExecutor one;
  for (const Case& c : cases) {
    Lightmap fast, reference;
    relight(g, c.p, executor, fast);
    relightReference(g, c.p, one, reference);
    const double d = relightDifference(fast, reference);
    EXPECT_LE(d, kRelightRelativeBound) << c.name;
    std::printf("  %-28s largest relative difference %.2e\n", c.name.c_str(), d);
    // A second relight into the same lightmap (its scratch reused) gives the same again.
    relight(g, c.p, executor, fast);
    EXPECT_LE(relightDifference(fast, reference), kRelightRelativeBound) << c.name << ", again";
  }
}

}  // namespace terralux::test
