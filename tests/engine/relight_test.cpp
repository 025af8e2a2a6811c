// The one-pass relight against the reference relight (the computation before the one-pass relight) on the
// demo terrain, and on small and odd-sized geometries where the bands and the window meet the
// edges.
#include <gtest/gtest.h>

#include <tuple>

#include "engine/terrain_generator.h"
#include "relight_match.h"

namespace terralux::test {
namespace {

LightingGeometry geometryOf(const Heightfield& f, int directions, Executor& ex) {
  HorizonOptions o;
  o.directions = directions;
  return LightingGeometry(f, makeHorizonMethod("sweep")->compute(f, o, ex), ex);
}

// The demo terrain as terralux-server serves it (512^2), 16 directions, three threads (bands
// of rows that recompute each other's edges), a morning and a grazing sun.
TEST(Relight, FastPathEqualsTheReferenceOnTheDemoTerrain) {
  ThreadPool pool(3);
  const Heightfield f = generateTerrain(TerrainSpec{});
  const LightingGeometry g = geometryOf(f, 16, pool);
  expectRelightMatchesReference(g, pool, 135, 30);
  expectRelightMatchesReference(g, pool, 80, 5);
}

// Geometries smaller than the window, odd sizes, odd direction counts and voids.
TEST(Relight, FastPathEqualsTheReferenceAtTheEdges) {
  ThreadPool pool(4);
  for (auto [w, h, d] : {std::tuple{5, 7, 8}, {37, 130, 9}, {200, 33, 16}}) {
    TerrainSpec s;
    s.width = w;
    s.height = h;
    s.seed = 11;
    Heightfield f = generateTerrain(s);
    f.setVoid(w / 2, h / 2);
    f.fillVoids();
    const LightingGeometry g = geometryOf(f, d, pool);
    SCOPED_TRACE(std::to_string(w) + " x " + std::to_string(h) + ", " + std::to_string(d));
    expectRelightMatchesReference(g, pool, 200, 40);
  }
}

}  // namespace
}  // namespace terralux::test
