// raster_diff A.tif BAND_A B BAND_B [--scale-b F] [--border N]: how far two rasters on the
// same grid agree, over samples valid in both (nodata and NaN left out) and away from the
// border. BAND_A = BAND_B = all pools every band k of A against band k of B. Prints one JSON
// line: mean absolute difference, median, 95th and 99th percentiles, samples compared.
// For bench/peers.sh and the GRASS agreement test.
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
    std::vector<std::pair<int, int>> pairs;
    if (std::string(argv[2]) == "all" && std::string(argv[4]) == "all") {
      std::unique_ptr<GDALDataset> da(static_cast<GDALDataset*>(GDALOpen(argv[1], GA_ReadOnly)));
      std::unique_ptr<GDALDataset> db(static_cast<GDALDataset*>(GDALOpen(argv[3], GA_ReadOnly)));
      if (!da || !db) throw std::runtime_error("cannot open the rasters");
      if (da->GetRasterCount() != db->GetRasterCount())
        throw std::runtime_error("the rasters differ in band count");
      for (int k = 1; k <= da->GetRasterCount(); ++k) pairs.emplace_back(k, k);
    } else {
      pairs.emplace_back(std::stoi(argv[2]), std::stoi(argv[4]));
    }
    std::vector<double> diff;
    for (const auto& [ka, kb] : pairs) {
      const Band a = readBand(argv[1], ka), b = readBand(argv[3], kb);
      if (a.width != b.width || a.height != b.height)
        throw std::runtime_error("the rasters differ in size");
      for (int r = border; r < a.height - border; ++r)
        for (int c = border; c < a.width - border; ++c) {
          const std::size_t i = static_cast<std::size_t>(r) * a.width + c;
          const double x = a.values[i], y = b.values[i] * scale;
          if (std::isfinite(x) && std::isfinite(y)) diff.push_back(std::fabs(x - y));
        }
    }
    if (diff.empty()) throw std::runtime_error("no sample valid in both");
    std::sort(diff.begin(), diff.end());
    double mean = 0;
    for (double d : diff) mean += d;
    mean /= static_cast<double>(diff.size());
    const auto q = [&](double p) { return diff[static_cast<std::size_t>(p * (diff.size() - 1))]; };
    std::printf("{\"mean_abs\": %.5f, \"median\": %.5f, \"p95\": %.5f, \"p99\": %.5f, "
                "\"samples\": %zu}\n", mean, q(0.5), q(0.95), q(0.99), diff.size());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "raster_diff: error: %s\n", e.what());
    return 1;
  }
}
