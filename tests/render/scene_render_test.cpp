// What a user sees: shadows darker than lit ground, black shadows without the sky, a picture
// lit by the sky alone without the sun, and no cracks between tiles of different levels.
// Lightmaps come from the engine; rendering is headless through EGL.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/far_field.h"
#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "engine/terrain_generator.h"
#include "gl_context.h"
#include "renderer.h"
#include "tone_map.h"

namespace terralux::render {
namespace {

// Flat ground, 65 x 65 samples of 10 m, with a 100 m wall along column 20; the sun in the
// west at 20 degrees throws its shadow 27 cells east (columns 21 to 47).
struct WallScene {
  Heightfield field;
  LightingGeometry geometry;
  WallScene() {
    std::vector<float> h(65 * 65, 0.f);
    for (int r = 0; r < 65; ++r) h[r * 65 + 20] = 100.f;
    field = Heightfield(65, 65, 10, 10, h);
    InlineExecutor ex;
    HorizonOptions o;
    geometry = LightingGeometry(field, makeHorizonMethod("sweep")->compute(field, o, ex), ex);
  }
  TileData tile(bool sun, bool sky) const {
    LightingParams p;
    p.sun_azimuth = radians(270);
    p.sun_elevation = radians(20);
    p.sun = sun;
    p.sky = sky;
    p.interreflection = InterreflectionMode::kNone;
    InlineExecutor ex;
    const Lightmap lm = relight(geometry, p, ex);
    TileData t;
    t.width = t.height = 65;
    t.dx = t.dy = 10;
    t.heights.assign(field.heights().begin(), field.heights().end());
    t.colour.assign(65 * 65 * 3, 180);
    for (const Rgb& e : lm.irradiance) t.lightmap.insert(t.lightmap.end(), {e.r, e.g, e.b});
    return t;
  }
};

// Renders a tile top-down onto 256 x 256 pixels; returns the grey value (green channel) at
// sample (col, row).
struct TopDown {
  std::unique_ptr<GlContext> ctx = makeHeadlessContext(256, 256, GlProfile::kCore33);
  std::vector<unsigned char> pixels;
  void render(const TileData& t) {
    RenderSettings s;
    s.detail_strength = 0;
    Renderer renderer(s);
    renderer.setTile(t);
    ctx->bindFramebuffer();
    renderer.draw(orthographic(0, 640, -640, 0, -1000, 1000), 0, 0);
    ctx->present();
    pixels = ctx->readPixels();
  }
  int at(int col, int row) const {
    const int px = static_cast<int>((col + 0.0) / 64 * 256), py = static_cast<int>(row / 64.0 * 256);
    return pixels[(static_cast<std::size_t>(std::min(py, 255)) * 256 + std::min(px, 255)) * 3 + 1];
  }
};

TEST(SceneRender, ShadowsAreDarkerSkyOffMakesThemBlackSunOffLeavesSkyLight) {
  const WallScene scene;
  TopDown view;
  view.render(scene.tile(true, true));
  const int shadow = view.at(34, 32), lit = view.at(56, 32);
  std::printf("sun and sky: shadow %d, lit %d (of 255)\n", shadow, lit);
  EXPECT_GT(lit, shadow + 40);  // the shadow is clearly darker
  EXPECT_GT(shadow, 10);        // but the sky lights it
  view.render(scene.tile(true, false));
  const int blackShadow = view.at(34, 32), sunLit = view.at(56, 32);
  std::printf("sun only: shadow %d, lit %d\n", blackShadow, sunLit);
  EXPECT_LE(blackShadow, 2);  // black: nothing but the sun, and it is blocked
  EXPECT_GT(sunLit, 60);
  // Sun off: every pixel is the colour times the tone-mapped sky-only lightmap.
  const TileData skyOnly = scene.tile(false, true);
  view.render(skyOnly);
  const float colour = srgbDecode(180 / 255.f);
  RenderSettings s;
  int worst = 0;
  for (int row = 4; row < 60; row += 5)
    for (int col = 4; col < 60; col += 5) {
      if (col == 19 || col == 20 || col == 21) continue;  // the wall's own slopes
      const float e = skyOnly.lightmap[(static_cast<std::size_t>(row) * 65 + col) * 3 + 1];
      const int expected = toByte(srgbEncode(colour * toneMap(e, s.exposure)));
      worst = std::max(worst, std::abs(view.at(col, row) - expected));
    }
  const int skyShadow = view.at(34, 32), skyLit = view.at(56, 32);
  std::printf("sky only: shadow region %d, open region %d; worst |pixel - expected| %d\n",
              skyShadow, skyLit, worst);
  EXPECT_LE(worst, 3);
  EXPECT_LT(skyLit, lit);                      // darker than with the sun
  EXPECT_LE(std::abs(skyLit - skyShadow), 12);  // and no sun shadow: only the wall's sky occlusion
}

// Tiles of 64: tile (0, 0) at level 0 beside level 1's samples of level-0 columns 64..128. A
// level-1 edge is smoothed, so its heights differ from level 0's along the seam; skirts must
// hide the gap. Compared with the same region drawn at level 0 only (no seam of levels), no
// pixel near the seam may show the background. Without skirts the same check must fail.
int crackPixels(bool skirts) {
  TerrainSpec spec;
  spec.width = 129;
  spec.height = 65;
  spec.cell_size = 30;
  spec.feature_size = 1500;  // rough: the smoothing of level 1 moves edge heights a lot
  spec.seed = 4;
  const Heightfield f0 = generateTerrain(spec);
  const Heightfield f1 = halveResolution(f0);
  auto tileOf = [](const Heightfield& f, int level, int x0, int w) {
    TileData t;
    t.key = {level, x0, 0};
    t.width = w;
    t.height = f.height();
    t.dx = f.dx();
    t.dy = f.dy();
    t.origin_x = x0 * f.dx();
    for (int r = 0; r < f.height(); ++r)
      for (int c = x0; c < x0 + w; ++c) t.heights.push_back(f.at(c, r));
    t.lightmap.assign(static_cast<std::size_t>(w) * t.height * 3, 800.f);
    return t;
  };
  RenderSettings s;
  s.detail_strength = 0;
  s.background = {1, 0, 1};
  s.min_height = 0;
  s.max_height = spec.relief;
  s.skirt_depth = skirts ? -1 : 0;
  const int size = 512;
  auto ctx = makeHeadlessContext(size, size, GlProfile::kCore33);
  FlyCamera cam;
  cam.x = 64 * 30 + 900;
  cam.y = -32 * 30 - 2600;
  cam.z = spec.relief + 4000;  // steep (about 60 degrees): no ray grazes past tile (0, 0)
  const double tx = 64 * 30 - cam.x, ty = -32 * 30 - cam.y, tz = spec.relief * 0.4 - cam.z;
  cam.yaw = std::atan2(tx, ty);
  cam.pitch = std::atan2(tz, std::hypot(tx, ty));
  const Mat4 vp = multiply(perspective(cam.fovy, 1.0, 5, 1e5), cam.view());
  auto render = [&](const std::vector<TileData>& tiles) {
    Renderer r(s);
    for (const auto& t : tiles) r.setTile(t);
    ctx->bindFramebuffer();
    r.draw(vp, 0, 0);
    ctx->present();
    return ctx->readPixels();
  };
  const auto mixed = render({tileOf(f0, 0, 0, 65), tileOf(f1, 1, 32, 33)});
  const auto reference = render({tileOf(f0, 0, 0, 65), tileOf(f0, 0, 64, 65)});
  // The seam in screen space: level-0 column 64 from row 8 to row 50, at its heights (away
  // from the terrain's north and south edges, whose outlines differ between the levels).
  auto project = [&](double x, double y, double z, double& sx, double& sy) {
    const float p[4] = {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z), 1};
    float q[4] = {0, 0, 0, 0};
    for (int row = 0; row < 4; ++row)
      for (int k = 0; k < 4; ++k) q[row] += vp[k * 4 + row] * p[k];
    sx = (q[0] / q[3] * 0.5 + 0.5) * size;
    sy = (0.5 - q[1] / q[3] * 0.5) * size;
  };
  auto isBackground = [&](const std::vector<unsigned char>& img, int x, int y) {
    const unsigned char* p = &img[(static_cast<std::size_t>(y) * size + x) * 3];
    return p[0] > 250 && p[1] < 5 && p[2] > 250;
  };
  int cracks = 0;
  std::vector<char> seen(static_cast<std::size_t>(size) * size, 0);
  for (int row = 8; row <= 50; ++row)
    for (double t = 0; t <= 1; t += 0.25) {
      double sx, sy;
      project(64 * 30.0, -(row + t) * 30.0, f0.at(64, row), sx, sy);
      for (int dy = -6; dy <= 6; ++dy)
        for (int dx = -6; dx <= 6; ++dx) {
          const int x = static_cast<int>(sx) + dx, y = static_cast<int>(sy) + dy;
          if (x < 0 || y < 0 || x >= size || y >= size || seen[y * size + x]) continue;
          seen[y * size + x] = 1;
          if (!isBackground(reference, x, y) && isBackground(mixed, x, y)) {
            ++cracks;
          }
        }
    }
  return cracks;
}

TEST(SceneRender, SkirtsLeaveNoCracksBetweenLevels) {
  const int without = crackPixels(false), with = crackPixels(true);
  std::printf("background pixels along the seam: %d without skirts, %d with\n", without, with);
  EXPECT_GT(without, 0);  // the check can see a crack
  EXPECT_EQ(with, 0);
}

}  // namespace
}  // namespace terralux::render
