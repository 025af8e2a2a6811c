// What the GDAL-facing files share: one-time driver registration and the last error text.
#pragma once

#include <string>

namespace terralux::geo::detail {

void registerGdal();         // GDALAllRegister once; errors reach users through exceptions
std::string lastGdalError();  // CPLGetLastErrorMsg, or a generic text when GDAL gave none

}  // namespace terralux::geo::detail
