// The renderer, headless through EGL (Mesa llvmpipe here): the multitexture combine is right
// pixel for pixel, for the GLSL path and the fixed-function path.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "gl_context.h"
#include "renderer.h"
#include "tone_map.h"

namespace terralux::render {
namespace {

// A 33 x 33 tile of 10 m cells with a colour and an HDR lightmap that vary in both axes.
TileData patternTile() {
  TileData t;
  t.width = t.height = 33;
  t.dx = t.dy = 10;
  const std::size_t n = 33 * 33;
  t.heights.resize(n);
  t.colour.resize(n * 3);
  t.lightmap.resize(n * 3);
  for (int r = 0; r < 33; ++r)
    for (int c = 0; c < 33; ++c) {
      const std::size_t i = static_cast<std::size_t>(r) * 33 + c;
      t.heights[i] = static_cast<float>(50 * std::sin(c * 0.3) * std::cos(r * 0.2));
      t.colour[3 * i] = static_cast<std::uint8_t>(40 + 6 * c);
      t.colour[3 * i + 1] = static_cast<std::uint8_t>(200 - 5 * r);
      t.colour[3 * i + 2] = static_cast<std::uint8_t>(90 + 3 * ((c + r) % 20));
      t.lightmap[3 * i] = static_cast<float>(30 * (c + r));  // 0 .. 1920 W/m^2
      t.lightmap[3 * i + 1] = static_cast<float>(25 * (64 - c) + 10 * r);
      t.lightmap[3 * i + 2] = static_cast<float>((c * r) % 400 + 100);
    }
  return t;
}

// Bilinear value of channel ch of a 3-channel grid at sample coordinates (x, y).
double bilinear(const auto& v, int w, int h, double x, double y, int ch) {
  const int c = std::clamp(static_cast<int>(x), 0, w - 2), r = std::clamp(static_cast<int>(y), 0, h - 2);
  const double fx = x - c, fy = y - r;
  auto at = [&](int cc, int rr) { return static_cast<double>(v[(static_cast<std::size_t>(rr) * w + cc) * 3 + ch]); };
  const double top = at(c, r) + fx * (at(c + 1, r) - at(c, r));
  const double bottom = at(c, r + 1) + fx * (at(c + 1, r + 1) - at(c, r + 1));
  return top + fy * (bottom - top);
}

struct Comparison {
  double mean = 0, max = 0, p99 = 0;
};

// Renders the tile top-down (orthographic, exactly covering the viewport) and compares every
// pixel with colour times the tone-mapped lightmap computed here.
Comparison renderAndCompare(bool fixedFunction) {
  const int size = 256;
  auto ctx = makeHeadlessContext(size, size,
                                 fixedFunction ? GlProfile::kCompatibility : GlProfile::kCore33);
  RenderSettings s;
  s.fixed_function = fixedFunction;
  s.detail_strength = 0;
  Renderer renderer(s);
  const TileData t = patternTile();
  renderer.setTile(t);
  ctx->bindFramebuffer();
  renderer.draw(orthographic(0, 320, -320, 0, -1000, 1000), 0, 0);
  ctx->present();
  const auto pixels = ctx->readPixels();
  const auto light8 = toneMappedLightmap(t.lightmap, s.exposure);
  std::vector<double> err;
  for (int py = 0; py < size; ++py)
    for (int px = 0; px < size; ++px) {
      const double x = (px + 0.5) / size * 32, y = (py + 0.5) / size * 32;  // in samples
      for (int ch = 0; ch < 3; ++ch) {
        const double colour = bilinear(t.colour, 33, 33, x, y, ch) / 255;
        double expected;
        if (fixedFunction) {
          expected = colour * bilinear(light8, 33, 33, x, y, ch) / 255;
        } else {
          const double light = toneMap(static_cast<float>(bilinear(t.lightmap, 33, 33, x, y, ch)), s.exposure);
          expected = srgbEncode(static_cast<float>(srgbDecode(static_cast<float>(colour)) * light));
        }
        const double got = pixels[(static_cast<std::size_t>(py) * size + px) * 3 + ch] / 255.0;
        err.push_back(std::fabs(got - expected) * 255);
      }
    }
  std::sort(err.begin(), err.end());
  Comparison c;
  for (double e : err) c.mean += e;
  c.mean /= static_cast<double>(err.size());
  c.max = err.back();
  c.p99 = err[static_cast<std::size_t>(0.99 * static_cast<double>(err.size() - 1))];
  std::printf("%s: %s; |pixel - expected| mean %.3f p99 %.2f max %.2f (of 255)\n",
              fixedFunction ? "fixed function" : "GLSL", GlContext::describe().c_str(), c.mean,
              c.p99, c.max);
  return c;
}

// Required: mean within 0.5 and 99 % of values within 2 of 255, all within 4 (8-bit textures,
// half-float lightmap texels and the rasteriser's 8-bit filter weights).
TEST(Render, GlslPathIsColourTimesToneMappedLightmap) {
  const Comparison c = renderAndCompare(false);
  EXPECT_LT(c.mean, 0.5);
  EXPECT_LE(c.p99, 2.0);
  EXPECT_LE(c.max, 4.0);
}

TEST(Render, FixedFunctionPathIsColourTimesToneMappedLightmap) {
  const Comparison c = renderAndCompare(true);
  EXPECT_LT(c.mean, 0.5);
  EXPECT_LE(c.p99, 2.0);
  EXPECT_LE(c.max, 4.0);
}

// The display curves as docs/viewer.md states them, written out here rather than taken from
// tone_map.h: the lightmap is tone-mapped by 1 - exp(-E exposure), multiplied by the
// sRGB-decoded colour and sRGB-encoded (IEC 61966-2-1: 12.92 v up to 0.0031308, else
// 1.055 v^(1 / 2.4) - 0.055; decoding its inverse, linear up to 0.04045).
double iecEncode(double v) {
  v = std::clamp(v, 0.0, 1.0);
  return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
}
double iecDecode(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

// A flat tile of one colour under one irradiance, drawn top-down; pixel() is its centre pixel
// (0..255 per channel).
class FlatTile {
 public:
  explicit FlatTile(bool fixedFunction)
      : ctx_(makeHeadlessContext(kSize, kSize,
                                 fixedFunction ? GlProfile::kCompatibility : GlProfile::kCore33)),
        renderer_(settings(fixedFunction)) {}

  std::array<int, 3> pixel(std::array<std::uint8_t, 3> colour, std::array<float, 3> irradiance,
                           float exposure) {
    renderer_.settings().exposure = exposure;
    TileData t;
    t.width = t.height = 33;
    t.dx = t.dy = 10;
    t.heights.assign(33 * 33, 0.0f);
    for (int i = 0; i < 33 * 33; ++i)
      for (int c = 0; c < 3; ++c) {
        t.colour.push_back(colour[c]);
        t.lightmap.push_back(irradiance[c]);
      }
    renderer_.setTile(t);  // replaces the last one; the fixed-function path tone-maps here
    ctx_->bindFramebuffer();
    renderer_.draw(orthographic(0, 320, -320, 0, -1000, 1000), 0, 0);
    ctx_->present();
    const auto pixels = ctx_->readPixels();
    const std::size_t centre = (static_cast<std::size_t>(kSize / 2) * kSize + kSize / 2) * 3;
    return {pixels[centre], pixels[centre + 1], pixels[centre + 2]};
  }

 private:
  static constexpr int kSize = 64;
  static RenderSettings settings(bool fixedFunction) {
    RenderSettings s;
    s.fixed_function = fixedFunction;
    s.detail_strength = 0;
    return s;
  }
  std::unique_ptr<GlContext> ctx_;
  Renderer renderer_;
};

// A flat lightmap of known irradiance read back through both paths equals the documented
// curves within 1 of 255 (8-bit framebuffer; the fixed-function path rounds the tone-mapped
// lightmap to 8 bits first and modulates, c l / 255). At exposure 1/400 the tone-mapped levels
// are 0.001, 0.02, 0.5 and 0.95, where a plain gamma 2.2 is off by 8, 4, 1 and 0 levels; the
// second exposure checks that exposure scales the irradiance.
TEST(Render, FlatLightmapFollowsTheToneCurveAndSrgb) {
  for (const bool fixedFunction : {false, true}) {
    FlatTile tile(fixedFunction);
    for (const float exposure : {1.0f / 400, 1.0f / 100}) {
      for (const auto& [colour, levels] :
           {std::pair{std::array<std::uint8_t, 3>{255, 255, 255}, std::array{0.001, 0.02, 0.5}},
            std::pair{std::array<std::uint8_t, 3>{60, 128, 200}, std::array{0.95, 0.5, 0.02}}}) {
        std::array<float, 3> e;
        for (int c = 0; c < 3; ++c)
          e[c] = static_cast<float>(-std::log(1 - levels[c]) / (1.0f / 400));
        const auto got = tile.pixel(colour, e, exposure);
        for (int c = 0; c < 3; ++c) {
          const double light = 1 - std::exp(-e[c] * static_cast<double>(exposure));
          const double expected = fixedFunction
                                      ? colour[c] * std::round(255 * iecEncode(light)) / 255
                                      : 255 * iecEncode(iecDecode(colour[c] / 255.0) * light);
          EXPECT_NEAR(got[c], expected, 1.0)
              << (fixedFunction ? "fixed function" : "GLSL") << ", exposure " << exposure
              << ", colour " << int{colour[c]} << ", irradiance " << e[c] << ", channel " << c;
        }
      }
    }
  }
}

}  // namespace
}  // namespace terralux::render
