// The one-pass relight against the reference relight (the computation before the one-pass relight) on
// real DEMs: a projected one with curvature, and SRTM with voids on steep slopes.
#include <gtest/gtest.h>

#include "dem_path.h"
#include "engine/horizon.h"
#include "geo/raster_io.h"
#include "relight_match.h"

namespace terralux::geo {
namespace {

LightingGeometry geometryOf(const Heightfield& f, Executor& ex) {
  HorizonOptions o;
  o.curvature = true;
  return LightingGeometry(f, makeHorizonMethod("sweep")->compute(f, o, ex), ex);
}

// bigtujunga (UTM 11N, 30 m, 1197 x 643): every sky model and interreflection form.
TEST(RelightRealDem, FastPathEqualsTheReferenceOnBigTujunga) {
  const auto path = test::requireDem("bigtujunga_utm11_30m.tif");
  if (path.empty()) return;
  ThreadPool pool(3);
  const LightingGeometry g = geometryOf(readTerrain(path.string()).field, pool);
  test::expectRelightMatchesReference(g, pool, 160, 25);
}

// N46E008 (SRTM, voids on steep slopes), a 512^2 crop with voids: they stay NaN.
TEST(RelightRealDem, FastPathEqualsTheReferenceWithVoids) {
  const auto path = test::requireDem("N46E008.tif");
  if (path.empty()) return;
  ThreadPool pool(3);
  const Heightfield f = readTerrain(path.string()).field.crop(400, 300, 512, 512);
  ASSERT_TRUE(f.hasVoids());
  test::expectRelightMatchesReference(geometryOf(f, pool), pool, 220, 12);
}

}  // namespace
}  // namespace terralux::geo
