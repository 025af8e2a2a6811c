// Terrain edits: the geometry brought up to date by recomputing only what can see the edit
// must equal a full recomputation of the edited terrain, value for value.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>

#include "engine/terrain_edit.h"
#include "engine/terrain_generator.h"

namespace terralux::test {
namespace {

// A crater of radius r (samples) and depth `depth` at (cx, cy), with a raised rim: the
// values to add over its bounding square.
HeightEdit crater(int cx, int cy, int r, float depth) {
  HeightEdit e;
  e.mode = EditMode::kAdd;
  e.rect = {cx - r, cy - r, cx + r + 1, cy + r + 1};
  for (int y = -r; y <= r; ++y)
    for (int x = -r; x <= r; ++x) {
      const double q = std::hypot(x, y) / r;
      e.values.push_back(q < 1 ? static_cast<float>(-depth * (1 - q * q) + 0.3 * depth * q * q)
                               : 0.0f);
    }
  return e;
}

bool sameBits(const void* a, const void* b, std::size_t n) { return std::memcmp(a, b, n) == 0; }

// Every array of two geometries, bit for bit; counts differing texels of the horizons.
void expectIdentical(const LightingGeometry& a, const LightingGeometry& b) {
  ASSERT_EQ(a.width, b.width);
  ASSERT_EQ(a.height, b.height);
  ASSERT_EQ(a.directions, b.directions);
  std::size_t differing = 0;
  for (int k = 0; k < a.directions; ++k)
    for (std::size_t i = 0; i < a.texels(); ++i)
      differing += !sameBits(&a.horizons.plane(k)[i], &b.horizons.plane(k)[i], sizeof(float));
  EXPECT_EQ(differing, 0u) << "horizon values differ from the full recomputation";
  EXPECT_TRUE(sameBits(a.normals.data(), b.normals.data(), a.normals.size() * sizeof(Vec3)));
  EXPECT_TRUE(sameBits(a.svf.data(), b.svf.data(), a.svf.size() * sizeof(float)));
  EXPECT_EQ(a.skyIndex, b.skyIndex);
  EXPECT_EQ(a.voids, b.voids);
  EXPECT_EQ(a.normalIndex, b.normalIndex);
}

struct Case {
  int width, height;
  double dx, dy;
  int directions;
  bool curvature;
  int cx, cy, r;
};

class UpdateGeometry : public ::testing::TestWithParam<Case> {};

TEST_P(UpdateGeometry, EqualsFullRecomputationOfTheEditedTerrain) {
  const Case c = GetParam();
  TerrainSpec spec;
  spec.width = c.width;
  spec.height = c.height;
  spec.seed = 11;
  Heightfield f = generateTerrain(spec);
  f = Heightfield(f.width(), f.height(), c.dx, c.dy,
                  std::vector<float>(f.heights().begin(), f.heights().end()));
  ThreadPool pool;
  HorizonOptions o;
  o.directions = c.directions;
  o.curvature = c.curvature;
  const auto sweep = makeHorizonMethod("sweep");
  const LightingGeometry before(f, sweep->compute(f, o, pool), pool);

  const Heightfield after = applyEdit(f, crater(c.cx, c.cy, c.r, 150));
  const SampleRect dirty = changedSamples(f, after);
  ASSERT_FALSE(dirty.empty());
  const GeometryUpdate up = updateGeometry(before, after, dirty, o, pool);
  const LightingGeometry full(after, sweep->compute(after, o, pool), pool);
  expectIdentical(up.geometry, full);

  // `changed` marks exactly the texels whose values differ from before.
  // and texelsSeeing, which needs no horizons, bounds them.
  const std::vector<std::uint8_t> seeing = texelsSeeing(after, o.directions, dirty);
  std::size_t changed = 0, wrongMarks = 0, unbounded = 0;
  for (std::size_t i = 0; i < full.texels(); ++i) {
    bool differs = !sameBits(&full.normals[i], &before.normals[i], sizeof(Vec3));
    for (int k = 0; k < o.directions; ++k)
      differs = differs || !sameBits(&full.horizons.plane(k)[i], &before.horizons.plane(k)[i],
                                     sizeof(float));
    changed += differs;
    wrongMarks += differs != (up.changed[i] != 0);
    unbounded += differs && !seeing[i];
  }
  EXPECT_EQ(wrongMarks, 0u);
  EXPECT_EQ(unbounded, 0u);
  EXPECT_GT(changed, 0u);
  const double all = static_cast<double>(full.texels()) * o.directions;
  std::printf("  %dx%d, %d directions, crater r=%d at (%d, %d): %zu texels changed (%.1f%%); "
              "horizons recomputed for %.1f%% of texel-directions\n",
              c.width, c.height, c.directions, c.r, c.cx, c.cy, changed,
              100.0 * changed / full.texels(), 100.0 * up.horizonTexels / all);
  // A small crater recomputes well under the whole field.
  EXPECT_LT(up.horizonTexels, 0.5 * all);
}

INSTANTIATE_TEST_SUITE_P(
    Craters, UpdateGeometry,
    ::testing::Values(Case{384, 320, 30, 30, 16, false, 190, 150, 8},
                      Case{384, 320, 30, 30, 16, true, 20, 300, 6},    // by a corner
                      Case{300, 340, 25, 40, 24, false, 299 - 5, 60, 5},  // east edge, dx != dy
                      Case{256, 256, 30, 30, 7, true, 128, 10, 4}));  // odd direction count

TEST(ApplyEdit, SetAndAddFollowVoidsAndValidateTheRectangle) {
  Heightfield f(8, 6, 1, 1);
  f.setVoid(2, 2);
  f.fillVoids();
  HeightEdit add;
  add.mode = EditMode::kAdd;
  add.rect = {1, 1, 4, 4};
  add.values = {5};
  const Heightfield a = applyEdit(f, add);
  EXPECT_EQ(a.at(1, 1), 5.0f);
  EXPECT_TRUE(a.isVoid(2, 2));  // adding to a void leaves a void
  EXPECT_EQ(a.at(5, 5), 0.0f);
  EXPECT_EQ(changedSamples(f, a), (SampleRect{1, 1, 4, 4}));

  HeightEdit set;
  set.rect = {2, 2, 4, 3};
  set.values = {7, NAN};
  const Heightfield s = applyEdit(f, set);
  EXPECT_FALSE(s.isVoid(2, 2));  // a number fills a void
  EXPECT_EQ(s.at(2, 2), 7.0f);
  EXPECT_TRUE(s.isVoid(3, 2));   // NaN makes one

  HeightEdit outside = add;
  outside.rect = {6, 4, 9, 6};
  EXPECT_THROW(applyEdit(f, outside), InvalidInput);
  HeightEdit wrongCount = set;
  wrongCount.values = {1, 2, 3};
  EXPECT_THROW(applyEdit(f, wrongCount), InvalidInput);
  HeightEdit nanAdd = add;
  nanAdd.values = {NAN};
  EXPECT_THROW(applyEdit(f, nanAdd), InvalidInput);
  EXPECT_TRUE(changedSamples(f, f).empty());
}

// 3e38 added twice overflows to infinity: refused, where it used to make samples voids.
TEST(ApplyEdit, AnAdditionPastTheLargestFloatIsRefused) {
  Heightfield f(4, 4, 1, 1);
  HeightEdit add;
  add.mode = EditMode::kAdd;
  add.rect = {0, 0, 2, 2};
  add.values = {3e38f};
  const Heightfield once = applyEdit(f, add);
  EXPECT_FALSE(once.isVoid(0, 0));
  EXPECT_THROW(applyEdit(once, add), InvalidInput);
  HeightEdit down = add;
  down.values = {-3e38f};
  EXPECT_NO_THROW(applyEdit(once, down));  // back to 0: finite
}

}  // namespace
}  // namespace terralux::test
