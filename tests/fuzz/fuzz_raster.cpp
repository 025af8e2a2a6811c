// libFuzzer target: any bytes as a raster file (GeoTIFF, or anything GDAL recognises),
// opened and read as a terrain the way terralux-server and terralux-bake do. A malformed
// file must end as RasterError, never a crash. std::bad_alloc is not caught: a size the loader
// cannot hold must be refused as RasterError before allocating (GDAL's own allocations for
// absurd headers show as libFuzzer out-of-memory, which run.sh ignores: README.md).
#include <cpl_vsi.h>

#include <cstddef>
#include <cstdint>
#include <string>

#include "geo/raster_source.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = "/vsimem/fuzz_input";
  VSILFILE* f = VSIFileFromMemBuffer(path.c_str(), const_cast<GByte*>(data),
                                     static_cast<vsi_l_offset>(size), FALSE);
  if (!f) return 0;
  VSIFCloseL(f);
  try {
    const terralux::geo::RasterSource source(path);
    // Bounded work: a header may claim any size.
    const int w = std::min(source.width(), 256), h = std::min(source.height(), 256);
    if (w > 0 && h > 0) (void)source.read(0, 0, w, h);
  } catch (const terralux::geo::RasterError&) {
  }
  VSIUnlink(path.c_str());
  return 0;
}
