// raster_diff A.tif BAND_A B BAND_B [--scale-b F] [--border N]: how far two rasters on the
// same grid agree, over samples valid in both (nodata and NaN left out) and away from the
// border. Prints one JSON line: mean absolute difference, 99th percentile, samples compared.
// For bench/peers.sh.
#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace {

struct Band {
  int width = 0, height = 0;
  std::vector<double> values;  // NaN for nodata
};

Band readBand(const std::string& path, int index) {
  std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  if (!ds) throw std::runtime_error(path + ": cannot open");
  if (index < 1 || index > ds->GetRasterCount())
    throw std::runtime_error(path + ": no band " + std::to_string(index));
  GDALRasterBand* b = ds->GetRasterBand(index);
  Band out{ds->GetRasterXSize(), ds->GetRasterYSize(), {}};
  out.values.resize(static_cast<std::size_t>(out.width) * out.height);
  if (b->RasterIO(GF_Read, 0, 0, out.width, out.height, out.values.data(), out.width,
                  out.height, GDT_Float64, 0, 0) != CE_None)
    throw std::runtime_error(path + ": cannot read");
  int has = 0;
  const double nodata = b->GetNoDataValue(&has);
  if (has)
    for (double& v : out.values)
      if (v == nodata) v = NAN;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 5) {
    std::fprintf(stderr, "usage: raster_diff A BAND_A B BAND_B [--scale-b F] [--border N]\n");
    return 2;
  }
  double scale = 1;
  int border = 0;
  for (int i = 5; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--scale-b") scale = std::stod(argv[i + 1]);
    else if (k == "--border") border = std::stoi(argv[i + 1]);
    else {
      std::fprintf(stderr, "raster_diff: unknown option %s\n", argv[i]);
      return 2;
    }
  }
  try {
    GDALAllRegister();
    const Band a = readBand(argv[1], std::stoi(argv[2])), b = readBand(argv[3], std::stoi(argv[4]));
    if (a.width != b.width || a.height != b.height)
      throw std::runtime_error("the rasters differ in size");
    std::vector<double> diff;
    for (int r = border; r < a.height - border; ++r)
      for (int c = border; c < a.width - border; ++c) {
        const std::size_t i = static_cast<std::size_t>(r) * a.width + c;
        const double x = a.values[i], y = b.values[i] * scale;
        if (std::isfinite(x) && std::isfinite(y)) diff.push_back(std::fabs(x - y));
      }
    if (diff.empty()) throw std::runtime_error("no sample valid in both");
    std::sort(diff.begin(), diff.end());
    double mean = 0;
    for (double d : diff) mean += d;
    mean /= static_cast<double>(diff.size());
    std::printf("{\"mean_abs\": %.5f, \"p99\": %.5f, \"samples\": %zu}\n", mean,
                diff[static_cast<std::size_t>(0.99 * (diff.size() - 1))], diff.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "raster_diff: error: %s\n", e.what());
    return 1;
  }
}
