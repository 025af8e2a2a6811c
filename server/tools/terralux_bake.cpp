// terralux-bake: offline horizons, sky view factor, sun shadows and lightmaps for one raster,
// in one process, like gdaldem. See docs/terralux-bake.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "engine/east_west_wrap.h"
#include "engine/horizon.h"
#include "engine/latitude_strips.h"
#include "engine/lighting_geometry.h"
#include "engine/lightmap.h"
#include "engine/terrain_generator.h"
#include "engine/true_azimuth.h"
#include "engine/window_lighting.h"
#include "geo/convergence.h"
#include "geo/exr_io.h"
#include "geo/raster_io.h"
#include "geo/sun_position.h"
#include "options.h"

namespace terralux::tools {
namespace {

using options::Option;
using options::Options;
using options::UsageError;
using options::maxThreads;


template <class Kind>
std::vector<std::string> namesOf(std::initializer_list<Kind> kinds, std::string_view (*name)(Kind)) {
  std::vector<std::string> out;
  for (Kind k : kinds) out.emplace_back(name(k));
  return out;
}

// Every option of every command, with its range: all are checked before any work.
const std::vector<Option>& optionSpecs() {
  using IM = InterreflectionMode;
  static const std::vector<Option> specs = {
      Option("dem", "PATH", "input raster (any GDAL format), or demo[:SIZE[:SEED]] for the "
                            "embedded procedural terrain (size in [2, 16384], default 512, 30 m cells)"),
      Option("out", "PATH", "output: .tif (GeoTIFF), .png (8-bit preview), .exr (lightmap only)"),
      Option("preview", "PATH", "also write an 8-bit PNG preview here"),
      Option("format", "NAME", "GeoTIFF flavour of .tif outputs: GTiff, or COG (Cloud "
                               "Optimized GeoTIFF, for tile servers)")
          .choice("output format", {"GTiff", "COG"}).byDefault("GTiff"),
      Option("co", "KEY=VALUE", "GDAL creation option for .tif outputs, as gdal_translate -co "
                                "(replaces the default of that key; default ZSTD level 1, "
                                "floating-point predictor)")
          .repeatable(),
      Option("method", "NAME", "horizon method")
          .choice("horizon method", horizonMethodNames()).byDefault("sweep"),
      Option("directions", "D", "horizon directions (seed always uses 8)")
          .integer(4, 1024).byDefault(HorizonOptions{}.directions).note("at least 4 directions"),
      Option("max-distance", "METRES",
             "search distance (default: the whole raster; scan: 32 cells)")
          .number(0, 1e8, true).note("max distance in metres"),
      Option("azimuth-tolerance", "DEG",
             "horizon: on projected rasters, each texel's bands are for its own true azimuths "
             "within this (see docs/terralux-bake.md)")
          .number(0, 10, true).byDefault(0.05),
      Option("latitude-tolerance", "REL",
             "geographic rasters: horizons blend runs at rows' cell sizes this close (relative)")
          .number(0, 1, true).byDefault(0.01),
      Option("no-curvature", "", "ignore earth curvature (default: on for rasters with a CRS)"),
      Option("curvature", "", "account for earth curvature even without a CRS"),
      Option("refraction", "K", "refraction coefficient for curvature")
          .number(0, 1, false, true).byDefault(HorizonOptions{}.refraction),
      Option("threads", "N", "worker threads, 0 = all cores")
          .integer(0, maxThreads()).byDefault(0),
      Option("sun", "AZ,EL", "sun azimuth (from true north) and elevation in degrees (shadow, "
                             "lightmap; default for lightmap 135,35)")
          .list({{"azimuth"}, {"elevation", -90, 90}}),
      Option("time", "ISO8601", "UTC time (e.g. 2024-06-21T10:00Z): the sun's position at the "
                                "raster's centre (georeferenced rasters), or for `sun`"),
      Option("lat", "DEG", "sun: latitude").number(-90, 90).note("latitude in degrees"),
      Option("lon", "DEG", "sun: longitude, east positive").number(-180, 360, false, true),
      Option("height", "M", "sun: height above the ellipsoid").number(-1000, 1e5).byDefault(geo::Observer{}.height_m),
      Option("pressure", "HPA", "sun: air pressure for refraction, 0 = none")
          .number(0, 2000).byDefault(geo::Observer{}.pressure_hpa),
      Option("temperature", "C", "sun: air temperature for refraction")
          .number(-100, 100).byDefault(geo::Observer{}.temperature_c),
      Option("delta-t", "S", "sun: TT - UT1 in seconds (default: from the leap seconds)")
          .number(-86400, 86400),
      Option("sun-radius", "DEG", "angular radius of the sun's disc")
          .number(0, 45, true, true).byDefault(degrees(kSunAngularRadius)),
      Option("sky", "MODEL", "sky model")
          .choice("sky model", namesOf({SkyModelKind::kUniform, SkyModelKind::kOvercast,
                                        SkyModelKind::kClear}, &skyModelName))
          .byDefault("clear"),
      Option("turbidity", "T", "clear-sky turbidity").number(1.7, 10).byDefault(SkyParams{}.turbidity),
      Option("sky-radiance", "L", "uniform sky radiance W/m^2/sr, or overcast zenith radiance "
                                  "(defaults 30 and 40)")
          .number(0, 1e6, true),
      Option("no-sun", "", "lightmap without direct sun"),
      Option("no-sky", "", "lightmap without sky light"),
      Option("interreflection", "FORM", "interreflection form")
          .choice("interreflection form",
                  namesOf({IM::kNone, IM::kNeighbourhood, IM::kLocal}, &interreflectionName))
          .byDefault("neighbourhood"),
      Option("albedo", "R[,G,B]", "surface albedo (default 0.2)")
          .list({{"red", 0, 1, true}, {"green", 0, 1, true}, {"blue", 0, 1, true}}, true),
      Option("normal-table", "", "the seed's 256-entry normal table for the sun term"),
      Option("sun-horizon", "HOW", "shadow, lightmap: the sun's horizon swept at its own "
                                   "azimuth (own), or interpolated between the directions")
          .choice("sun horizon", {"own", "interpolated"}).byDefault("own"),
      Option("quantity", "Q", "lightmap quantity: irradiance (W/m^2) or radiance (W/m^2/sr)")
          .choice("lightmap quantity", {"irradiance", "radiance"}).byDefault("irradiance"),
      Option("exposure", "X", "multiplier before 8-bit sRGB encoding (default 1/1500 for "
                              "irradiance)")
          .number(0, 1e6, true),
      Option("exr-pixel", "TYPE", "EXR pixel type").choice("EXR pixel type", {"half", "float"})
          .byDefault("half"),
      Option("help", "", "show this help"),
  };
  return specs;
}

constexpr const char* kUsage =
    "usage: terralux-bake horizon|svf|shadow|lightmap --dem PATH --out PATH [options]\n"
    "       terralux-bake sun --time ISO8601 --lat DEG --lon DEG [--height M] [--pressure HPA]\n"
    "                     [--temperature C]\n"
    "       terralux-bake dem --dem PATH --out FILE.tif   (the input's heights, e.g. the demo)\n";

void progress(const std::string& msg) { std::fprintf(stderr, "terralux-bake: %s\n", msg.c_str()); }

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

std::string extensionOf(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

geo::Terrain loadTerrain(const std::string& dem) {
  if (dem == "demo" || dem.rfind("demo:", 0) == 0) {
    TerrainSpec spec;
    if (dem.size() > 5) {
      const std::string rest = dem.substr(5);
      const auto colon = rest.find(':');
      try {
        spec.width = spec.height = std::stoi(rest.substr(0, colon));
        if (colon != std::string::npos)
          spec.seed = static_cast<std::uint32_t>(std::stoul(rest.substr(colon + 1)));
      } catch (const std::exception&) {
        throw UsageError("--dem: '" + dem + "' is not demo[:SIZE[:SEED]]");
      }
      if (spec.width < 2 || spec.width > 16384)
        throw UsageError("--dem: demo size must be in [2, 16384]");
    }
    geo::Terrain t;
    t.field = generateTerrain(spec);
    t.georef.geotransform = {0, spec.cell_size, 0, 0, 0, -spec.cell_size};
    t.description = "demo terrain " + std::to_string(spec.width) + " x " +
                    std::to_string(spec.height) + ", seed " + std::to_string(spec.seed);
    return t;
  }
  geo::requireRaster(dem);
  return geo::readTerrain(dem);
}

HorizonOptions horizonOptions(const Options& o, const geo::Terrain& t) {
  HorizonOptions h;
  h.directions = static_cast<int>(o.integer("directions"));
  h.max_distance = o.number("max-distance", h.max_distance);
  h.curvature = t.georef.hasCrs();
  if (o.has("curvature")) h.curvature = true;
  if (o.has("no-curvature")) h.curvature = false;
  if (o.has("curvature") && o.has("no-curvature"))
    throw UsageError("--curvature and --no-curvature contradict each other");
  h.refraction = o.number("refraction");
  h.validate();
  const std::string method = o.text("method");
  if (method == "seed" && o.has("max-distance"))
    progress("warning: seed's two directions along the sun's path search the full distance");
  if (method == "seed" && o.has("directions"))
    progress("warning: seed always uses its 8 directions; --directions is unused");
  return h;
}

// Horizons along the grid on the terrain's own metric: on a geographic raster each row's cell
// size (engine/latitude_strips.h), elsewhere the raster's one.
HorizonField gridHorizons(const HorizonMethod& method, const geo::Terrain& t,
                          const HorizonOptions& ho, const Options& o, Executor& ex) {
  if (t.row_dx.empty()) return method.compute(t.field, ho, ex);
  const double tolerance = o.number("latitude-tolerance");
  progress("geographic: " + std::to_string(latitudeKnots(t.row_dx, t.row_dy, tolerance).size()) +
           " runs for each row's own cell size");
  return latitudeTrueHorizons(method, t.field, t.row_dx, t.row_dy, ho, tolerance, ex);
}

// The horizon at the sun's own grid azimuth on the grid the lighting uses (padded as it is):
// the method's one-direction walk, or on geographic and global rasters the same path as the
// lighting's horizons turned onto it (4 directions).
std::vector<float> sunHorizon(const HorizonMethod& method, const geo::Terrain& t,
                              const HorizonOptions& ho, const Options& o, double gridAzimuth,
                              int pad, Executor& ex) {
  if (t.row_dx.empty() && pad == 0) return method.computeAlong(t.field, ho, gridAzimuth, ex);
  HorizonOptions turned = ho;
  turned.directions = 4;
  turned.azimuth_offset = std::fmod(gridAzimuth, 2 * kPi);
  HorizonField along = gridHorizons(method, t, turned, o, ex);
  if (pad > 0) along = wrapColumns(along, pad);
  const auto plane = along.plane(0);
  return {plane.begin(), plane.end()};
}

geo::UtcTime parseTime(const Options& o) {
  try {
    return geo::parseIso8601(o.required("time"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--time: ") + e.what());
  }
}

// The sun from --sun, or from --time at the raster's centre, as {grid azimuth, elevation}:
// azimuths are given (and computed) from true north, and a projected grid's north is off true
// north by the meridian convergence gamma, so the grid azimuth is the true one minus gamma.
std::vector<double> sunAngles(const Options& o, const geo::Terrain& t, bool required) {
  if (o.has("sun") && o.has("time")) throw UsageError("give --sun or --time, not both");
  if (required && !o.has("sun") && !o.has("time"))
    throw UsageError("--sun AZ,EL (or --time) is required");
  std::vector<double> sun = o.has("sun") ? o.numbers("sun") : std::vector<double>{135, 35};
  if (o.has("time")) {
    const auto centre = centreLatLon(t.georef, t.field.width(), t.field.height());
    if (!centre)
      throw UsageError("--time needs a georeferenced raster (this one has no CRS); use --sun");
    geo::Observer where;
    where.latitude_deg = centre->first;
    where.longitude_deg = centre->second;
    const geo::SunPosition p = geo::sunPosition(parseTime(o), where);
    progress("sun at " + o.text("time") + " over " + std::to_string(where.latitude_deg) +
             ", " + std::to_string(where.longitude_deg) + ": azimuth " +
             std::to_string(p.azimuth_deg) + ", elevation " + std::to_string(p.elevation_deg));
    sun = {p.azimuth_deg, p.elevation_deg};
  }
  const double gamma = geo::meridianConvergenceDeg(t.georef, t.field.width(), t.field.height());
  if (gamma != 0)
    progress("meridian convergence " + std::to_string(gamma) + " degrees: grid azimuth " +
             std::to_string(std::fmod(sun[0] - gamma + 360.0, 360.0)));
  sun[0] = std::fmod(sun[0] - gamma + 360.0, 360.0);
  return sun;
}

LightingParams lightingParams(const Options& o, const std::vector<double>& sun) {
  LightingParams p;
  p.sun_azimuth = radians(sun[0]);
  p.sun_elevation = radians(sun[1]);
  p.sun_radius = radians(o.number("sun-radius"));
  p.sun = !o.has("no-sun");
  p.sky = !o.has("no-sky");
  p.sky_params.model = skyModelFromName(o.text("sky"));
  p.sky_params.turbidity = o.number("turbidity");
  if (o.has("sky-radiance")) {
    const float l = static_cast<float>(o.number("sky-radiance", 0));
    p.sky_params.uniform_radiance = {l, l, l};
    p.sky_params.overcast_zenith_radiance = l;
  }
  p.interreflection = interreflectionFromName(o.text("interreflection"));
  if (o.has("albedo")) {
    const auto a = o.numbers("albedo");
    p.albedo = {static_cast<float>(a[0]), static_cast<float>(a[1]), static_cast<float>(a[2])};
  }
  p.normal_table = o.has("normal-table");
  p.validate();
  return p;
}

std::vector<std::uint8_t> grey8(std::span<const float> v, double lo, double hi) {
  std::vector<std::uint8_t> out(v.size());
  for (std::size_t i = 0; i < v.size(); ++i)
    out[i] = std::isfinite(v[i]) ? static_cast<std::uint8_t>(std::lround(
                                       255 * std::clamp((v[i] - lo) / (hi - lo), 0.0, 1.0)))
                                 : 0;
  return out;
}

// --format and --co, checked against GDAL's own option list of the driver.
geo::WriteOptions writeOptions(const Options& o) {
  geo::WriteOptions w;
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
void writeScalar(const Options& o, const geo::Terrain& t, std::span<const float> values,
                 const std::string& description, double lo, double hi) {
  const std::string out = o.required("out");
  const int w = t.field.width(), h = t.field.height();
  const std::string ext = extensionOf(out);
  if (ext == ".tif" || ext == ".tiff")
    geo::writeGeoTiff(out, w, h, {values}, {description}, t.georef, writeOptions(o));
  else if (ext == ".png")
    geo::writePng(out, w, h, 1, grey8(values, lo, hi));
  else
    throw UsageError("--out: " + out + ": write .tif or .png");
  if (o.has("preview")) geo::writePng(o.text("preview"), w, h, 1, grey8(values, lo, hi));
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
    const geo::WriteOptions written = writeOptions(o);
    const geo::Terrain t = loadTerrain(o.required("dem"));
    std::vector<float> z(t.field.heights().begin(), t.field.heights().end());
    for (std::size_t i = 0; i < z.size(); ++i)
      if (t.field.voidMask()[i]) z[i] = NAN;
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
  if (lightmap) {
    const std::string ext = extensionOf(out);
    if (ext != ".exr" && ext != ".tif" && ext != ".tiff" && ext != ".png")
      throw UsageError("--out: " + out + ": write .exr, .tif or .png");
  }
  const std::string quantity = o.text("quantity");
  const std::string exrPixel = o.text("exr-pixel");
  const geo::WriteOptions written = writeOptions(o);

  auto t0 = std::chrono::steady_clock::now();
  const geo::Terrain terrain = loadTerrain(dem);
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
    const std::string ext = extensionOf(out);
    if (ext != ".tif" && ext != ".tiff")
      throw UsageError("--out: horizon writes one band per direction: use .tif");
    // Degrees in place: no second copy of every band.
    std::vector<std::span<const float>> bands;
    std::vector<std::string> names;
    std::vector<geo::MetadataItems> bandItems;
    for (int k = 0; k < horizons.directions(); ++k) {
      const auto p = horizons.plane(k);
      pool.parallelFor(p.size(), [&](std::size_t i0, std::size_t i1) {
        for (std::size_t i = i0; i < i1; ++i) p[i] = static_cast<float>(degrees(p[i]));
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
    if (o.has("preview")) {
      std::vector<float> highest(horizons.texels(), -90.0f);
      for (const auto& d : bands)
        for (std::size_t i = 0; i < d.size(); ++i) highest[i] = std::max(highest[i], d[i]);
      geo::writePng(o.text("preview"), w, h, 1, grey8(highest, 0, 45));
    }
    progress("wrote " + out);
    return 0;
  }

  // Lighting works on the grid: normals and the sun's grid azimuth (sunAngles) share its frame.
  HorizonField horizons = gridHorizons(*method, terrain, ho, o, pool);
  progress("horizons done in " + std::to_string(secondsSince(t0)) + " s");
  // A global raster is lit padded with the other side's columns (the normals' neighbours and
  // the interreflection window), and cropped back.
  const int pad = wraps ? relightApron(light) + 1 : 0;
  const LightingGeometry geometry(wraps ? wrapColumns(f, pad) : f,
                                  wraps ? wrapColumns(horizons, pad) : std::move(horizons), pool);
  // The sun's own horizon (docs/speed-accuracy.md: interpolated between 16 directions, a low
  // sun's shadow edges are misplaced; with its own, the lightmap error falls 2 to 4 times).
  std::vector<float> ownSun;
  LightingParams lit = light;
  if (command != "svf" && o.text("sun-horizon") == "own") {
    t0 = std::chrono::steady_clock::now();
    ownSun = sunHorizon(*method, terrain, ho, o, light.sun_azimuth, pad, pool);
    lit.sun_horizon = ownSun;
    progress("the sun's own horizon in " + std::to_string(secondsSince(t0)) + " s");
  }
  auto unpadded = [&](const auto& values) {
    using T = typename std::decay_t<decltype(values)>::value_type;
    return cropColumns(std::span<const T>(values.data(), values.size()), geometry.width, pad, w);
  };
  if (command == "svf") {
    writeScalar(o, terrain, unpadded(geometry.svf), "sky_view_factor", 0, 1);
  } else if (command == "shadow") {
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
    const std::vector<Rgb> values = quantity == "radiance" ? lm.radiance() : lm.irradiance;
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
    if (o.has("preview"))
      geo::writePng(o.text("preview"), w, h, 3, encodeSrgb8(values, exposure));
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
