// terralux-bake's options: every command's, with their ranges and defaults.
#include "bake_options.h"

#include <string>
#include <vector>

#include "engine/horizon.h"
#include "engine/lightmap.h"
#include "engine/sky.h"
#include "engine/sun.h"
#include "geo/sun_position.h"

namespace terralux::tools {

using options::Option;
using options::maxThreads;

namespace {

template <class Kind>
std::vector<std::string> namesOf(std::initializer_list<Kind> kinds, std::string_view (*name)(Kind)) {
  std::vector<std::string> out;
  for (Kind k : kinds) out.emplace_back(name(k));
  return out;
}

}  // namespace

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
      Option("fill-voids", "", "fill the DEM's voids as gdal_fillnodata.py does (inverse "
                               "distance, then smoothing) and light them from the filled ground"),
      Option("fill-distance", "SAMPLES", "--fill-voids: search distance (as -md)")
          .number(0, 10000, true).byDefault(100),
      Option("fill-smoothing", "N", "--fill-voids: 3x3 smoothing passes (as -si)")
          .integer(0, 100).byDefault(0),
      Option("void-mask", "HOW", "--fill-voids: voids written as the bands' nodata, or lit as "
                                 "ground with a mask band marking them")
          .choice("void mask", {"nodata", "band"}).byDefault("nodata"),
      Option("help", "", "show this help"),
  };
  return specs;
}

const char* const kUsage =
    "usage: terralux-bake horizon|svf|shadow|lightmap --dem PATH --out PATH [options]\n"
    "       terralux-bake sun --time ISO8601 --lat DEG --lon DEG [--height M] [--pressure HPA]\n"
    "                     [--temperature C]\n"
    "       terralux-bake dem --dem PATH --out FILE.tif   (the input's heights, e.g. the demo)\n";

}  // namespace terralux::tools
