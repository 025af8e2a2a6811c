// Running terralux-bake as a user would, and reading its GeoTIFFs back with GDAL: what the
// bake tests share (bake_test.cpp, bake_output_test.cpp).
#pragma once

#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "scratch_dir.h"

namespace terralux::test {

inline std::filesystem::path scratch() { return scratchDir("terralux-bake-test-"); }

struct BakeRun {
  int status;
  std::string err;
};

inline BakeRun bake(const std::string& args) {
  const std::filesystem::path errFile = scratch() / "stderr.txt";
  const std::string cmd = std::string(TERRALUX_BAKE) + " " + args + " 2>" + errFile.string();
  const int raw = std::system(cmd.c_str());
  std::ifstream in(errFile);
  std::stringstream ss;
  ss << in.rdbuf();
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, ss.str()};
}

struct Closer {
  void operator()(GDALDataset* d) const { GDALClose(d); }
};
inline std::unique_ptr<GDALDataset, Closer> open(const std::filesystem::path& p) {
  GDALAllRegister();
  return std::unique_ptr<GDALDataset, Closer>(
      static_cast<GDALDataset*>(GDALOpen(p.c_str(), GA_ReadOnly)));
}

inline std::vector<float> band(GDALDataset* ds, int b) {
  const int w = ds->GetRasterXSize(), h = ds->GetRasterYSize();
  std::vector<float> v(static_cast<std::size_t>(w) * h);
  EXPECT_EQ(ds->GetRasterBand(b)->RasterIO(GF_Read, 0, 0, w, h, v.data(), w, h, GDT_Float32, 0, 0),
            CE_None);
  return v;
}

inline std::string imageStructure(GDALDataset* ds, const char* key) {
  const char* v = ds->GetMetadataItem(key, "IMAGE_STRUCTURE");
  return v ? v : "";
}

}  // namespace terralux::test
