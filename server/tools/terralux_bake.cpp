// terralux-bake: offline horizons, sky view factor, sun shadows and lightmaps for one raster,
// in one process, like gdaldem. See docs/terralux-bake.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <unistd.h>

#include "bake_inputs.h"
#include "bake_options.h"
#include "engine/east_west_wrap.h"
#include "engine/horizon.h"
#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "engine/true_azimuth.h"
#include "engine/window_lighting.h"
#include "geo/convergence.h"
#include "geo/exr_io.h"
#include "geo/raster_io.h"
#include "geo/sun_position.h"
#include "common/options.h"

namespace terralux::tools {
namespace {

using options::Options;
using options::UsageError;

std::string extensionOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

std::vector<std::uint8_t> grey8(std::span<const float> v, double lo, double hi) {
  std::vector<std::uint8_t> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    out[i] = std::isfinite(v[i]) ? static_cast<std::uint8_t>(std::lround(
                                       255 * std::clamp((v[i] - lo) / (hi - lo), 0.0, 1.0)))
                                 : 0;
  return out;
}

// The folder of `path` exists and takes files, or a usage error naming `option`.
void requireWritableFolder(const std::string& option, const std::string& path) {
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  const std::string shown = dir.empty() ? "." : dir.string();
  std::error_code ec;
  if (!std::filesystem::is_directory(dir.empty() ? "." : dir, ec))
    throw UsageError("--" + option + ": " + path + ": the folder " + shown + " does not exist");
  if (access(shown.c_str(), W_OK) != 0)
    throw UsageError("--" + option + ": " + path + ": the folder " + shown + " is not writable");
}

// Every output of `command` checked before any input is read: the extension it can write,
// a folder that exists and takes files, and --preview likewise.
void checkOutputs(const std::string& command, const Options& o) {
  const std::string out = o.required("out");
  const std::string ext = extensionOf(out);
  const bool tif = ext == ".tif" || ext == ".tiff";
  if ((command == "horizon" || command == "dem") && !tif)
    throw UsageError("--out: " + out + ": " + command + " writes a GeoTIFF (one band per " +
                     (command == "horizon" ? "direction" : "raster") + "): use .tif");
  if ((command == "svf" || command == "shadow") && !tif && ext != ".png")
    throw UsageError("--out: " + out + ": write .tif or .png");
  if (command == "lightmap" && !tif && ext != ".png" && ext != ".exr")
    throw UsageError("--out: " + out + ": write .exr, .tif or .png");
  if (o.text("void-mask") == "band" && !tif)
    throw UsageError("--void-mask band: " + out + " cannot hold a mask band; write .tif, or "
                     "use --void-mask nodata");
  requireWritableFolder("out", out);
  if (o.has("preview")) {
    if (extensionOf(o.text("preview")) != ".png")
      throw UsageError("--preview: " + o.text("preview") + ": the preview is a .png");
    requireWritableFolder("preview", o.text("preview"));
  }
}

// Writes the preview; if that fails, the main output goes too (nothing half-done is left).
template <class Write>
void writePreview(const Options& o, Write&& write) {
  if (!o.has("preview")) return;
  try {
    write(o.text("preview"));
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(o.required("out"), ec);
    throw;
  }
}

// --format and --co, checked against GDAL's own option list of the driver.
// --fill-voids: the DEM's voids (withFilledVoids), and whether they are written as nodata
// (--void-mask nodata) or kept, with a mask band (band).
std::vector<std::uint8_t> gVoids;
bool gVoidsAsNodata = true;

// Each output's values at the DEM's voids as nodata (NaN) under --fill-voids with
// --void-mask nodata: the products are the filled DEM's, the voids stay unknown.
template <typename T>
std::vector<T> voidsAsNodata(std::span<const T> values) {
  std::vector<T> out(values.begin(), values.end());
  if (!gVoidsAsNodata || gVoids.size() != out.size()) return out;
  T nodata{};
  if constexpr (std::is_same_v<T, Rgb>)
    nodata = {NAN, NAN, NAN};
  else
    nodata = NAN;
  for (std::size_t i = 0; i < out.size(); ++i)
    if (gVoids[i]) out[i] = nodata;
  return out;
}

geo::WriteOptions writeOptions(const Options& o) {
  geo::WriteOptions w;
  if (!gVoids.empty() && !gVoidsAsNodata) {
    w.valid_mask.resize(gVoids.size());
    for (std::size_t i = 0; i < gVoids.size(); ++i) w.valid_mask[i] = gVoids[i] ? 0 : 255;
  }
  w.format = o.text("format");
  w.creation_options = o.all("co");
  try {
    geo::checkWriteOptions(w);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--co: ") + e.what());
  }
  return w;
}

// Writes a single-band result as GeoTIFF or PNG, and the optional preview.
void writeScalar(const Options& o, const geo::Terrain& t, std::span<const float> result,
                 const std::string& description, double lo, double hi) {
  const std::vector<float> values = voidsAsNodata(result);
  const std::string out = o.required("out");
  const int w = t.field.width(), h = t.field.height();
  if (extensionOf(out) == ".png")  // the extensions were checked before any work
    geo::writePng(out, w, h, 1, grey8(values, lo, hi));
  else
    geo::writeGeoTiff(out, w, h, {values}, {description}, t.georef, writeOptions(o));
  writePreview(o, [&](const std::string& p) { geo::writePng(p, w, h, 1, grey8(values, lo, hi)); });
}

// terralux-bake sun: one JSON object with the sun's position, sunrise and sunset.
int runSun(const Options& o) {
  geo::Observer where;
  if (!o.has("lat") || !o.has("lon")) throw UsageError("sun needs --lat and --lon");
  where.latitude_deg = o.number("lat");
  where.longitude_deg = o.number("lon");
  where.height_m = o.number("height");
  where.pressure_hpa = o.number("pressure");
  where.temperature_c = o.number("temperature");
  if (o.has("delta-t")) where.delta_t_s = o.number("delta-t");
  const geo::UtcTime t = parseTime(o);
  geo::SunPosition p;
  geo::SunTimes times;
  try {
    p = geo::sunPosition(t, where);
    times = geo::sunriseSunset(t, where);
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }
  auto iso = [](const std::optional<geo::UtcTime>& v) {
    return v ? "\"" + geo::formatIso8601(*v) + "\"" : std::string("null");
  };
  std::printf("{\"time\": \"%s\", \"azimuth_deg\": %.6f, \"zenith_deg\": %.6f, "
              "\"elevation_deg\": %.6f, \"sunrise\": %s, \"sunset\": %s}\n",
              geo::formatIso8601(t).c_str(), p.azimuth_deg, p.zenith_deg, p.elevation_deg,
              iso(times.sunrise).c_str(), iso(times.sunset).c_str());
  return 0;
}

int run(const std::string& command, const Options& o) {
  if (command == "sun") return runSun(o);
  if (command == "dem") {
    // The input's heights as a Float32 GeoTIFF: exports the procedural terrain, or converts
    // any GDAL raster (voids as nodata).
    const std::string out = o.required("out");
    checkOutputs(command, o);
    writeOptions(o);  // --co checked before the DEM is read
    gVoidsAsNodata = o.text("void-mask") == "nodata";
    const geo::Terrain t = withFilledVoids(loadTerrain(o.required("dem")), o, gVoids);
    const geo::WriteOptions written = writeOptions(o);  // with the mask band, if any
    geo::streamRasterWrites(written);  // read: from here the block cache only holds writes back
    std::vector<float> z(t.field.heights().begin(), t.field.heights().end());
    for (std::size_t i = 0; i < z.size(); ++i)
      if (t.field.voidMask()[i]) z[i] = NAN;
    z = voidsAsNodata(std::span<const float>(z));
    geo::writeGeoTiff(out, t.field.width(), t.field.height(), {z}, {"height"}, t.georef,
                      written);
    progress("wrote " + out);
    return 0;
  }
  if (command != "horizon" && command != "svf" && command != "shadow" && command != "lightmap")
    throw UsageError("unknown command '" + command +
                     "' (known: horizon, svf, shadow, lightmap, sun, dem)");
  const std::string out = o.required("out");
  const std::string dem = o.required("dem");
  const auto chosen = makeHorizonMethod(o.text("method"));
  const int threads = static_cast<int>(o.integer("threads"));
  const bool lightmap = command == "lightmap";
  checkOutputs(command, o);
  const std::string quantity = o.text("quantity");
  const std::string exrPixel = o.text("exr-pixel");
  geo::WriteOptions written = writeOptions(o);  // checked before any work

  auto t0 = std::chrono::steady_clock::now();
  gVoidsAsNodata = o.text("void-mask") == "nodata";
  const geo::Terrain terrain = withFilledVoids(loadTerrain(dem), o, gVoids);
  written = writeOptions(o);  // with the mask band, if any
  // Read: from here on GDAL's block cache would only hold the results' tiles back from the
  // compressors (bigtujunga's 16 bands: written in 0.30 to 0.33 s with the reader's 128 MB,
  // 0.17 to 0.18 s with 8).
  geo::streamRasterWrites(written);
  const Heightfield& f = terrain.field;
  // A global raster closes east-west: horizons see across the antimeridian.
  const bool wraps = geo::wrapsEastWest(terrain.georef, f.width());
  const EastWestWrap wrapping(*chosen);
  const HorizonMethod* method = wraps ? &wrapping : chosen.get();
  const HorizonOptions ho = horizonOptions(o, terrain);
  const LightingParams light =
      command == "shadow" || lightmap
          ? lightingParams(o, sunAngles(o, terrain, command == "shadow"))
          : LightingParams{};
  progress("read " + terrain.description + ": " + std::to_string(f.width()) + " x " +
           std::to_string(f.height()) + ", cell " + std::to_string(f.dx()) + " x " +
           std::to_string(f.dy()) + " m" + (f.hasVoids() ? ", with voids" : "") +
           (ho.curvature ? ", curvature on" : ", curvature off") +
           (wraps ? ", wraps east-west" : "") + " in " +
           std::to_string(secondsSince(t0)) + " s");

  ThreadPool pool(threads);
  t0 = std::chrono::steady_clock::now();
  progress("horizons: " + std::string(method->name()) + ", " + std::to_string(ho.directions) +
           " directions, " + std::to_string(pool.concurrency()) + " threads ...");
  const int w = f.width(), h = f.height();

  if (command == "horizon") {
    // Bands name true azimuths: on a projected grid each texel's own (geo/convergence.h).
    const ConvergenceMap gamma = geo::convergenceMap(terrain.georef, w, h);
    const double tolerance = radians(o.number("azimuth-tolerance"));
    if (gamma.max() != 0 || gamma.min() != 0)
      progress("meridian convergence " + std::to_string(degrees(gamma.min())) + " to " +
               std::to_string(degrees(gamma.max())) + " degrees: " +
               std::to_string(trueAzimuthRuns(gamma, tolerance)) + " runs for true azimuths");
    HorizonField horizons = terrain.row_dx.empty()
                                      ? trueAzimuthHorizons(*method, f, ho, gamma, tolerance, pool)
                                      : gridHorizons(*method, terrain, ho, o, pool);
    progress("horizons done in " + std::to_string(secondsSince(t0)) + " s");
    // Degrees in place: no second copy of every band.
    std::vector<std::span<const float>> bands;
    std::vector<std::string> names;
    std::vector<geo::MetadataItems> bandItems;
    for (int k = 0; k < horizons.directions(); ++k) {
      const auto p = horizons.plane(k);
      const bool masked = gVoidsAsNodata && gVoids.size() == p.size();  // --void-mask nodata
      pool.parallelFor(p.size(), [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i)
          p[i] = masked && gVoids[i] ? NAN : static_cast<float>(degrees(p[i]));
      });
      bands.emplace_back(p);
      char name[64];
      std::snprintf(name, sizeof name, "azimuth=%g", degrees(horizons.azimuth(k)));
      names.emplace_back(name);
      bandItems.push_back({{"AZIMUTH_DEG", name + 8}});
    }
    char range[96];
    std::snprintf(range, sizeof range, "%.6f,%.6f", degrees(gamma.min()), degrees(gamma.max()));
    geo::WriteOptions described = written;
    described.metadata = {{"AZIMUTH_REFERENCE", "true north, clockwise"},
                          {"MERIDIAN_CONVERGENCE_RANGE_DEG", range},
                          {"AZIMUTH_TOLERANCE_DEG", std::to_string(o.number("azimuth-tolerance"))},
                          {"HORIZON_UNIT", "degrees above the horizontal"}};
    described.band_metadata = std::move(bandItems);
    t0 = std::chrono::steady_clock::now();
    geo::writeGeoTiff(out, w, h, bands, names, terrain.georef, described);
    progress("written in " + std::to_string(secondsSince(t0)) + " s");
    writePreview(o, [&](const std::string& p) {
      std::vector<float> highest(horizons.texels(), -90.0f);
      for (const auto& d : bands)
        for (std::size_t i = 0; i < d.size(); ++i) highest[i] = std::max(highest[i], d[i]);
      geo::writePng(p, w, h, 1, grey8(highest, 0, 45));
    });
    progress("wrote " + out);
    return 0;
  }

  // Lighting works on the grid: normals and the sun's grid azimuth (sunAngles) share its frame.
  HorizonField horizons = gridHorizons(*method, terrain, ho, o, pool);
  progress("horizons done in " + std::to_string(secondsSince(t0)) + " s");
  if (command == "svf") {
    // Normals and the sky view factor only. A global raster's normals see across its seam:
    // taken on the grid padded by a column each side and cropped back (the horizons, already
    // swept around the globe, need no padding).
    BigVector<float> svf;
    if (wraps) {
      const auto padded = computeNormals(wrapColumns(f, 1));
      const auto normals = cropColumns(std::span<const Vec3>(padded.data(), padded.size()),
                                       w + 2, 1, w);
      svf = skyViewFactors(normals, f.voidMask(), horizons, pool);
    } else {
      svf = skyViewFactors(f, horizons, pool);
    }
    writeScalar(o, terrain, std::span<const float>(svf.data(), svf.size()), "sky_view_factor", 0, 1);
    progress("wrote " + out);
    return 0;
  }
  // A global raster is lit padded with the other side's columns (the normals' neighbours and
  // the interreflection window), and cropped back.
  const int pad = wraps ? relightApron(light) + 1 : 0;
  // (wrapped is bound by name: `wraps ? wrapColumns(f, pad) : f` would copy an unwrapped f.)
  std::optional<Heightfield> wrapped;
  if (wraps) wrapped = wrapColumns(f, pad);
  const LightingGeometry geometry(wraps ? *wrapped : f,
                                  wraps ? wrapColumns(horizons, pad) : std::move(horizons), pool);
  // The sun's own horizon (docs/speed-accuracy.md: interpolated between 16 directions, a low
  // sun's shadow edges are misplaced; with its own, the lightmap error falls 2 to 4 times).
  std::vector<float> ownSun;
  LightingParams lit = light;
  if (o.text("sun-horizon") == "own") {
    t0 = std::chrono::steady_clock::now();
    ownSun = sunHorizon(*method, terrain, ho, o, light.sun_azimuth, pad, pool);
    lit.sun_horizon = ownSun;
    progress("the sun's own horizon in " + std::to_string(secondsSince(t0)) + " s");
  }
  auto unpadded = [&](const auto& values) {
    using T = typename std::decay_t<decltype(values)>::value_type;
    return cropColumns(std::span<const T>(values.data(), values.size()), geometry.width, pad, w);
  };
  if (command == "shadow") {
    const auto v = sunVisibility(geometry, lit.sun_azimuth, lit.sun_elevation,
                                 lit.sun_radius, pool, lit.sun_horizon);
    writeScalar(o, terrain, unpadded(v), "sun_visible_fraction", 0, 1);
  } else {
    t0 = std::chrono::steady_clock::now();
    Lightmap lm = relight(geometry, lit, pool);
    lm.irradiance = unpadded(lm.irradiance);
    lm.width = w;
    progress("relit in " + std::to_string(secondsSince(t0)) + " s (sun " +
             std::to_string(degrees(light.sun_azimuth)) + ", " +
             std::to_string(degrees(light.sun_elevation)) + " deg, sky " +
             std::string(skyModelName(light.sky_params.model)) + ")");
    const std::vector<Rgb> values = voidsAsNodata(std::span<const Rgb>(
        quantity == "radiance" ? lm.radiance() : lm.irradiance));
    const double meanAlbedo = (light.albedo.r + light.albedo.g + light.albedo.b) / 3.0;
    const double exposure = o.number(
        "exposure", quantity == "radiance" ? kPi / (1500.0 * std::max(meanAlbedo, 1e-3)) : 1.0 / 1500);
    const std::string ext = extensionOf(out);
    if (ext == ".exr") {
      geo::writeExr(out, w, h, values,
                    exrPixel == "float" ? geo::ExrPixel::kFloat : geo::ExrPixel::kHalf);
    } else if (ext == ".png") {
      geo::writePng(out, w, h, 3, encodeSrgb8(values, exposure));
    } else {
      std::vector<float> channel[3];
      for (int c = 0; c < 3; ++c) {
        channel[c].resize(values.size());
        for (std::size_t i = 0; i < values.size(); ++i) channel[c][i] = values[i][c];
      }
      geo::writeGeoTiff(out, w, h, {channel[0], channel[1], channel[2]},
                        {quantity + "_red", quantity + "_green", quantity + "_blue"},
                        terrain.georef, written);
    }
    writePreview(o, [&](const std::string& p) {
      geo::writePng(p, w, h, 3, encodeSrgb8(values, exposure));
    });
  }
  progress("wrote " + out);
  return 0;
}

}  // namespace
}  // namespace terralux::tools

int main(int argc, char** argv) {
  using namespace terralux;
  using namespace terralux::tools;
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::fputs(kUsage, argc < 2 ? stderr : stdout);
    std::fputs(Options::help(optionSpecs()).c_str(), argc < 2 ? stderr : stdout);
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  // Every error ends with one line and exit 1 (usage, input, I/O, memory); nothing escapes main.
  try {
    const Options options(optionSpecs(), argc, argv, 2);
    if (options.has("help")) {
      std::fputs(kUsage, stdout);
      std::fputs(Options::help(optionSpecs()).c_str(), stdout);
      return 0;
    }
    return run(command, options);
  } catch (const UsageError& e) {
    return options::fail("terralux-bake", e.what(), 1);
  } catch (const InvalidInput& e) {
    return options::fail("terralux-bake", e.what(), 1);
  } catch (const std::bad_alloc&) {
    return options::fail("terralux-bake", "out of memory", 1);
  } catch (const std::exception& e) {
    return options::fail("terralux-bake", e.what(), 1);
  } catch (...) {
    return options::fail("terralux-bake", "unexpected failure", 1);
  }
}
