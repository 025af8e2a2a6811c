// What the GDAL-facing files share: one-time driver registration, the last error text, and
// datasets that close themselves.
#pragma once

#include <gdal_priv.h>

#include <memory>
#include <string>

namespace terralux::geo::detail {

// A GDAL dataset closed when it goes.
struct DatasetCloser {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
using DatasetPtr = std::unique_ptr<GDALDataset, DatasetCloser>;

void registerGdal();         // GDALAllRegister once; errors reach users through exceptions
std::string lastGdalError();  // CPLGetLastErrorMsg, or a generic text when GDAL gave none

}  // namespace terralux::geo::detail
