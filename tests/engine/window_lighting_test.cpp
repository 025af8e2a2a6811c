// A window lit on its own (relightWindow) against the whole geometry lit at once: the apron
// it reads follows the interreflection radius, so the window's texels come out the same.
#include <gtest/gtest.h>

#include <cmath>

#include "engine/errors.h"
#include "engine/terrain_generator.h"
#include "engine/window_lighting.h"
#include "scenes.h"

namespace terralux::test {
namespace {

TEST(WindowLighting, TheApronIsTheInterreflectionRadius) {
  LightingParams p;
  for (int r : {1, 16, 24}) {
    p.interreflection_radius = r;
    p.interreflection = InterreflectionMode::kNeighbourhood;
    EXPECT_EQ(relightApron(p), r);
    p.interreflection = InterreflectionMode::kLocal;
    EXPECT_EQ(relightApron(p), 0);
    p.interreflection = InterreflectionMode::kNone;
    EXPECT_EQ(relightApron(p), 0);
  }
}

// For radii below, at and above the engine's default, an interior window and one at the
// geometry's corner equal the whole geometry's lightmap there within 1e-5 relative (the
// tolerance of the service's stitched tiles), the neighbourhood bounce included.
TEST(WindowLighting, AWindowEqualsTheWholeGeometryForEveryRadius) {
  TerrainSpec s;
  s.width = s.height = 128;
  s.seed = 5;
  const Heightfield f = generateTerrain(s);
  InlineExecutor ex;
  HorizonOptions o;
  const LightingGeometry g(f, makeHorizonMethod("sweep")->compute(f, o, ex), ex);
  LightingParams p;
  p.albedo = {0.3f, 0.3f, 0.3f};
  for (int r : {4, 16, 30}) {
    p.interreflection_radius = r;
    const Lightmap whole = relight(g, p, ex);
    for (const SampleRect w : {SampleRect{40, 50, 80, 90}, SampleRect{0, 0, 33, 20}}) {
      const Lightmap part = relightWindow(g, w, p);
      ASSERT_EQ(part.width, w.x1 - w.x0);
      ASSERT_EQ(part.height, w.y1 - w.y0);
      double worst = 0;
      for (int y = w.y0; y < w.y1; ++y)
        for (int x = w.x0; x < w.x1; ++x) {
          const double a = whole.irradiance[std::size_t(y) * g.width + x].g;
          const double b = part.irradiance[std::size_t(y - w.y0) * part.width + x - w.x0].g;
          worst = std::max(worst, std::fabs(a - b) / std::max(std::fabs(a), 1e-3));
        }
      EXPECT_LT(worst, 1e-5) << "radius " << r << " window at " << w.x0 << "," << w.y0;
    }
  }
  EXPECT_THROW(relightWindow(g, {100, 100, 140, 120}, p), InvalidInput);
}

}  // namespace
}  // namespace terralux::test
