#include "geo/raster_metadata.h"

#include <gdal_priv.h>

#include "geo/gdal_util.h"
#include "geo/raster_io.h"

namespace terralux::geo {

void addMetadata(const std::string& path, const MetadataItems& dataset,
                 const std::vector<MetadataItems>& bands) {
  detail::registerGdal();
  GDALDataset* ds = static_cast<GDALDataset*>(GDALOpen(path.c_str(), GA_Update));
  if (!ds) throw RasterError(path + ": cannot open to add metadata: " + detail::lastGdalError());
  for (const auto& [key, value] : dataset) ds->SetMetadataItem(key.c_str(), value.c_str());
  for (std::size_t b = 0; b < bands.size(); ++b) {
    GDALRasterBand* band = ds->GetRasterBand(static_cast<int>(b) + 1);
    if (!band) {
      GDALClose(ds);
      throw RasterError(path + ": has no band " + std::to_string(b + 1));
    }
    for (const auto& [key, value] : bands[b]) band->SetMetadataItem(key.c_str(), value.c_str());
  }
  GDALClose(ds);  // writes the items into the file
}

}  // namespace terralux::geo
