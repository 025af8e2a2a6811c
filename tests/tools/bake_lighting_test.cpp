// terralux-bake's lighting options, each shown to reach the lightmap it writes, against what
// the option means on a scene whose answer is known without the engine: open flat ground
// (sky view 1, no interreflection), a plane whose horizon towards its uphill side is its own
// slope, and relations between products of one terrain (local interreflection from the
// svf product, radiance from irradiance, the preview from the values). The sun's own light
// is the engine's directNormalIrradiance, itself checked against published air masses and
// extinction in tests/engine/sun_test.cpp.
#include <ImfChannelList.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "engine/sun.h"
#include "test_rasters.h"
#include "tools/bake_run.h"

namespace {

namespace fs = std::filesystem;
using namespace terralux::test;
constexpr double kPi = 3.14159265358979323846;

// A 32 x 32 DEM of 30 m cells without a CRS (no curvature), heights z(col, row).
template <typename Z>
fs::path dem(const std::string& name, Z z) {
  const fs::path p = scratch() / (name + ".tif");
  std::vector<float> v(32 * 32);
  for (int r = 0; r < 32; ++r)
    for (int c = 0; c < 32; ++c) v[static_cast<std::size_t>(r) * 32 + c] = static_cast<float>(z(c, r));
  writeRaster(p, 32, 32, v, {0, 30, 0, 0, 0, -30}, 0);
  return p;
}

// The lightmap (three bands, row-major) that `args` bake from `input`.
struct Bands {
  std::vector<float> r, g, b;
};
Bands lightmap(const fs::path& input, const std::string& args, const std::string& product = "lightmap") {
  const fs::path out = scratch() / "lit.tif";
  const BakeRun run = bake(product + " --dem " + input.string() + " " + args + " --out " + out.string());
  EXPECT_EQ(run.status, 0) << args << ": " << run.err;
  auto ds = open(out);
  if (!ds) return {};
  if (ds->GetRasterCount() < 3) return {band(ds.get(), 1), {}, {}};
  return {band(ds.get(), 1), band(ds.get(), 2), band(ds.get(), 3)};
}

fs::path flat() { return dem("flat", [](int, int) { return 100.0; }); }

TEST(BakeLighting, SkyModelsAndRadiancesOnOpenGroundAreTheirClosedForms) {
  // Uniform L: pi L. CIE overcast of zenith radiance Lz: 7 pi Lz / 9. Every texel, every
  // channel, within the sector table's 5e-4. Neither radiance is its default (30, 40).
  const Bands uniform = lightmap(flat(), "--no-sun --sky uniform --sky-radiance 35");
  const Bands overcast = lightmap(flat(), "--no-sun --sky overcast --sky-radiance 50");
  ASSERT_EQ(uniform.g.size(), 1024u);
  ASSERT_EQ(overcast.g.size(), 1024u);
  for (std::size_t i = 0; i < 1024; ++i) {
    for (const float v : {uniform.r[i], uniform.g[i], uniform.b[i]})
      ASSERT_NEAR(v / (kPi * 35), 1, 5e-4) << i;
    for (const float v : {overcast.r[i], overcast.g[i], overcast.b[i]})
      ASSERT_NEAR(v / (7 * kPi * 50 / 9), 1, 5e-4) << i;
  }
}

TEST(BakeLighting, SunAndTurbidityOnOpenGroundAreTheBeamOnAHorizontalSurface) {
  // The sun alone at 35 degrees: DNI(35, T) sin 35 per channel, at turbidity 2 and 6; with
  // the sky, the sum of the sun alone and the sky alone (light adds).
  for (const double t : {2.0, 6.0}) {
    const std::string turbidity = " --turbidity " + std::to_string(t);
    const Bands sun = lightmap(flat(), "--sun 135,35 --no-sky" + turbidity);
    const Bands sky = lightmap(flat(), "--sun 135,35 --no-sun" + turbidity);
    const Bands both = lightmap(flat(), "--sun 135,35" + turbidity);
    ASSERT_EQ(both.g.size(), 1024u);
    const terralux::Rgb dni = terralux::directNormalIrradiance(35 * kPi / 180, t);
    const double s = std::sin(35 * kPi / 180);
    for (std::size_t i : {0u, 500u, 1023u}) {
      EXPECT_NEAR(sun.r[i] / (dni.r * s), 1, 1e-4) << "turbidity " << t;
      EXPECT_NEAR(sun.g[i] / (dni.g * s), 1, 1e-4) << "turbidity " << t;
      EXPECT_NEAR(sun.b[i] / (dni.b * s), 1, 1e-4) << "turbidity " << t;
      EXPECT_GT(sky.g[i], 0) << "turbidity " << t;
      EXPECT_NEAR(both.g[i] / (sun.g[i] + sky.g[i]), 1, 1e-5) << "turbidity " << t;
    }
  }
}

// On a plane rising 20 degrees to the south, the horizon of every texel but the last row
// towards the south is 20 degrees: a sun there at 21 degrees with a disc of radius 2 shows
// V(x) = 1/2 + (x sqrt(1 - x^2) + asin x) / pi of it, x = (21 - 20) / 2; the real sun's
// 0.2666 degrees all of it; at 19 degrees, V(-1/2).
TEST(BakeLighting, TheSunsRadiusIsTheDiscBehindTheHorizon) {
  const fs::path plane = dem("plane", [](int, int r) { return std::tan(20 * kPi / 180) * 30 * r; });
  auto v = [](double x) { return 0.5 + (x * std::sqrt(1 - x * x) + std::asin(x)) / kPi; };
  const Bands wide = lightmap(plane, "--sun 180,21 --sun-radius 2", "shadow");
  const Bands real = lightmap(plane, "--sun 180,21", "shadow");
  const Bands low = lightmap(plane, "--sun 180,19 --sun-radius 2", "shadow");
  ASSERT_EQ(wide.r.size(), 1024u);
  for (int r = 2; r < 28; r += 5)
    for (int c = 2; c < 30; c += 9) {
      const std::size_t i = static_cast<std::size_t>(r) * 32 + c;
      EXPECT_NEAR(wide.r[i], v(0.5), 2e-3) << c << ", " << r;
      EXPECT_NEAR(real.r[i], 1, 1e-6) << c << ", " << r;
      EXPECT_NEAR(low.r[i], v(-0.5), 2e-3) << c << ", " << r;
    }
}

// On the demo terrain under a uniform sky: the local form is E / (1 - rho (1 - SVF)) with
// the svf product's SVF, per channel with the albedo given per channel; neighbourhood
// interreflection adds light exactly where the SVF is below 1; radiance is albedo / pi
// times irradiance.
TEST(BakeLighting, InterreflectionFormsAlbedoAndRadianceFollowTheirDefinitions) {
  const std::string demo = "demo:64";
  const BakeRun svfRun = bake("svf --dem demo:64 --out " + (scratch() / "svf.tif").string());
  ASSERT_EQ(svfRun.status, 0) << svfRun.err;
  const std::vector<float> svf = band(open(scratch() / "svf.tif").get(), 1);
  const std::string sky = " --no-sun --sky uniform --sky-radiance 30 --albedo 0.3,0.4,0.5";
  const fs::path in = demo;  // a "path" that the bake reads as the demo terrain
  const Bands none = lightmap(in, "--interreflection none" + sky);
  const Bands local = lightmap(in, "--interreflection local" + sky);
  const Bands nb = lightmap(in, "--interreflection neighbourhood" + sky);
  const Bands radiance = lightmap(in, "--interreflection local --quantity radiance" + sky);
  ASSERT_EQ(svf.size(), 4096u);
  ASSERT_EQ(local.g.size(), 4096u);
  int below = 0;
  for (std::size_t i = 0; i < svf.size(); ++i) {
    const double open = 1 - svf[i];
    EXPECT_NEAR(local.r[i], none.r[i] / (1 - 0.3 * open), 1e-4 * none.r[i]) << i;
    EXPECT_NEAR(local.g[i], none.g[i] / (1 - 0.4 * open), 1e-4 * none.g[i]) << i;
    EXPECT_NEAR(local.b[i], none.b[i] / (1 - 0.5 * open), 1e-4 * none.b[i]) << i;
    EXPECT_NEAR(radiance.g[i], 0.4 / kPi * local.g[i], 1e-5 * local.g[i]) << i;
    if (open > 1e-4) {
      ++below;
      EXPECT_GT(nb.g[i], none.g[i]) << i;
    } else {
      EXPECT_NEAR(nb.g[i], none.g[i], 1e-5 * none.g[i]) << i;
    }
  }
  EXPECT_GT(below, 1000);  // mountains: most texels see terrain
}

// --exposure scales what the 8-bit preview encodes: each pixel is the IEC 61966-2-1 sRGB
// code of the value times the exposure (written here, not the engine's encoder); and
// --exr-pixel float writes FLOAT channels where the default writes HALF.
TEST(BakeLighting, ExposureAndExrPixelTypeReachTheirFiles) {
  const fs::path values = scratch() / "lit.tif", preview = scratch() / "lit.png";
  const BakeRun run = bake("lightmap --dem demo:64 --sun 135,35 --exposure 0.002 --out " +
                           values.string() + " --preview " + preview.string());
  ASSERT_EQ(run.status, 0) << run.err;
  const std::vector<float> g = band(open(values).get(), 2);
  const std::vector<float> code = band(open(preview).get(), 2);
  ASSERT_EQ(code.size(), g.size());
  auto srgb = [](double v) {
    v = std::clamp(v, 0.0, 1.0);
    return 255 * (v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055);
  };
  for (std::size_t i = 0; i < g.size(); i += 37) EXPECT_NEAR(code[i], srgb(g[i] * 0.002), 0.51) << i;

  for (const auto& [option, type] : {std::pair{"", Imf::HALF}, std::pair{" --exr-pixel float", Imf::FLOAT}}) {
    const fs::path exr = scratch() / "lit.exr";
    const BakeRun r = bake("lightmap --dem demo:32 --sun 135,35 --out " + exr.string() + option);
    ASSERT_EQ(r.status, 0) << r.err;
    Imf::InputFile file(exr.c_str());
    const Imf::Channel* ch = file.header().channels().findChannel("G");
    ASSERT_NE(ch, nullptr);
    EXPECT_EQ(ch->type, type) << "'" << option << "'";
  }
}

}  // namespace
