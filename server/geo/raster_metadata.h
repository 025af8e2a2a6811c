// Metadata added to a raster already written (GDAL's KEY=VALUE items, on the dataset and on
// its bands), kept apart from the write path so that what a band means can be said without
// touching how its pixels are encoded.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace terralux::geo {

using MetadataItems = std::vector<std::pair<std::string, std::string>>;

// Sets `dataset` items on the raster and bands[b] on band b + 1. Throws RasterError naming
// the file when it cannot be opened for update or a band is missing.
void addMetadata(const std::string& path, const MetadataItems& dataset,
                 const std::vector<MetadataItems>& bands);

}  // namespace terralux::geo
