#include "peer_import.h"

#include <gdal_priv.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "engine/math.h"

namespace terralux::bench {

Raster readRaster(const std::string& path) {
  GDALAllRegister();
  std::unique_ptr<GDALDataset> ds(static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_ReadOnly)));
  if (!ds) throw std::runtime_error(path + ": cannot open");
  Raster out{ds->GetRasterXSize(), ds->GetRasterYSize(), {}, {}};
  for (int i = 1; i <= ds->GetRasterCount(); ++i) {
    GDALRasterBand* b = ds->GetRasterBand(i);
    std::vector<float> v(static_cast<std::size_t>(out.width) * out.height);
    if (b->RasterIO(GF_Read, 0, 0, out.width, out.height, v.data(), out.width, out.height,
                    GDT_Float32, 0, 0) != CE_None)
      throw std::runtime_error(path + ": cannot read band " + std::to_string(i));
    int has = 0;
    const double nodata = b->GetNoDataValue(&has);
    if (has)
      for (float& x : v)
        if (x == static_cast<float>(nodata)) x = NAN;
    out.bands.push_back(std::move(v));
    out.descriptions.emplace_back(b->GetDescription());
  }
  return out;
}

double grassMapAzimuth(const std::string& name, const std::string& base) {
  // "<base>_<ddd>" or "<base>_<ddd>_<d...>": as many decimals as the step has.
  if (name.size() <= base.size() + 1 || name.compare(0, base.size() + 1, base + "_") != 0)
    throw std::runtime_error(name + ": not a r.horizon map name of " + base);
  std::string angle = name.substr(base.size() + 1);
  std::replace(angle.begin(), angle.end(), '_', '.');
  std::size_t used = 0;
  const double ccw = std::stod(angle, &used);
  if (used != angle.size()) throw std::runtime_error(name + ": not a r.horizon map name");
  return std::fmod(std::fmod(90.0 - ccw, 360.0) + 360.0, 360.0);
}

HorizonField horizonsFromDegrees(std::vector<std::pair<double, std::vector<float>>> planes,
                                 int width, int height, const std::string& what) {
  if (planes.size() < 4) throw std::runtime_error(what + ": fewer than 4 directions");
  std::sort(planes.begin(), planes.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  const int d = static_cast<int>(planes.size());
  HorizonField h(d, width, height);
  for (int k = 0; k < d; ++k) {
    if (std::fabs(planes[k].first - 360.0 * k / d) > 1e-6) {
      std::ostringstream m;
      m << what << ": azimuths are not k * 360 / " << d << ":";
      for (const auto& p : planes) m << ' ' << p.first;
      throw std::runtime_error(m.str());
    }
    auto out = h.plane(k);
    for (std::size_t i = 0; i < out.size(); ++i)
      out[i] = static_cast<float>(radians(planes[k].second[i]));
  }
  return h;
}

HorizonField importGrassHorizons(const std::string& dir, const std::string& base) {
  std::vector<std::pair<double, std::vector<float>>> planes;
  int w = 0, h = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    const std::string stem = e.path().stem().string();
    if (e.path().extension() != ".tif" || stem.rfind(base + "_", 0) != 0) continue;
    Raster r = readRaster(e.path().string());
    if ((w && (r.width != w || r.height != h)) || r.bands.size() != 1)
      throw std::runtime_error(e.path().string() + ": not one band of the other maps' size");
    w = r.width;
    h = r.height;
    planes.emplace_back(grassMapAzimuth(stem, base), std::move(r.bands[0]));
  }
  return horizonsFromDegrees(std::move(planes), w, h, dir);
}

HorizonField importBakeHorizons(const std::string& path) {
  Raster r = readRaster(path);
  std::vector<std::pair<double, std::vector<float>>> planes;
  for (std::size_t k = 0; k < r.bands.size(); ++k) {
    const std::string& d = r.descriptions[k];
    if (d.rfind("azimuth=", 0) != 0)
      throw std::runtime_error(path + ": band " + std::to_string(k + 1) + " has no azimuth=");
    planes.emplace_back(std::stod(d.substr(8)), std::move(r.bands[k]));
  }
  return horizonsFromDegrees(std::move(planes), r.width, r.height, path);
}

}  // namespace terralux::bench
