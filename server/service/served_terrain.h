// A terrain as the server serves it: its pyramid levels, tiling and edits, held in memory or
// read from its raster a window at a time.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "engine/far_field.h"
#include "engine/terrain_edit.h"
#include "engine/terrain_generator.h"
#include "geo/raster_io.h"
#include "geo/raster_source.h"
#include "service/coarse_levels.h"
#include "service/writer_first_mutex.h"

namespace terralux::service {

struct TerrainOptions {
  int tile_size = 256;  // texels per tile side
  int directions = 16;  // horizon directions
  // Windowed terrains: samples of terrain read around a tile for its near-field horizons;
  // beyond them the far field takes over.
  int apron = 80;
  // Windowed terrains: the coarse levels kept in memory (for the far field and for coarse
  // tiles) start at the first level whose heights fit in this many bytes.
  std::size_t coarse_bytes = std::size_t{128} << 20;
  // Windowed terrains: rasters of at most this many cells build those levels from every
  // base sample before serving (equal to halving the whole raster); larger ones from their
  // overviews, or one base sample in 2^L, and serve within seconds (coarse_levels.h). A
  // tile's clipmap windows over this many base cells are read the same way.
  std::int64_t whole_read_cells = std::numeric_limits<std::int64_t>::max();
};

// A tile of a level.
struct TileRef {
  int level, x, y;
  auto operator<=>(const TileRef&) const = default;
};

// The size of a level: level l + 1 has (n + 1) / 2 samples per side of level l's n, and
// twice its cell size.
struct LevelShape {
  int width = 0, height = 0;
  double dx = 1, dy = 1;
};

// A terrain as served: its pyramid levels and tiling. Either held in memory whole (every
// level, exact whole-level horizons), or windowed: read from its raster a window at a time,
// with only the coarse levels in memory, so that terrains larger than memory can be served.
class ServedTerrain {
 public:
  // In memory: every level is held.
  ServedTerrain(std::string name, geo::Terrain terrain, const TerrainOptions& options);
  // Windowed: levels finer than the first one that fits options.coarse_bytes are read from
  // `raster` on demand. Reads the coarse levels as readCoarseLevel does.
  ServedTerrain(std::string name, std::shared_ptr<const geo::RasterSource> raster,
                const TerrainOptions& options);

  const std::string& name() const { return name_; }
  const geo::Georeference& georef() const { return georef_; }
  const std::string& description() const { return description_; }
  bool windowed() const { return raster_ != nullptr; }
  const TerrainOptions& options() const { return options_; }
  int tileSize() const { return options_.tile_size; }
  int directions() const { return options_.directions; }
  int levels() const { return static_cast<int>(shapes_.size()); }
  const LevelShape& shape(int level) const { return shapes_[level]; }
  // The first level held in memory (0 for in-memory terrains).
  int firstHeldLevel() const { return firstHeld_; }
  // A held level (level >= firstHeldLevel()).
  const Heightfield& heldLevel(int level) const { return held_[level - firstHeld_]; }
  // The level's columns close east-west: a global geographic raster (geo::wrapsEastWest),
  // at a level of whole base cells (its width divides by 2^level). Its windows may then run
  // past either side: column c is column c mod width.
  bool closesEastWest(int level) const {
    return wraps_ && shapes_[0].width % (1 << level) == 0;
  }
  // A window of a held level, inside it or, where it closes east-west, past its sides. The
  // caller holds editMutex() shared for in-memory terrains.
  Heightfield heldWindow(int level, const Window& w) const;
  // Heights of a window of a level (inside it, or past its sides where it closes east-west),
  // read from the raster when not held. Voids are flagged and filled as in Heightfield.
  // `version`, when given, is set to the version the heights are of.
  Heightfield heights(int level, const Window& w, std::uint64_t* version = nullptr) const;
  // The held levels as a height pyramid for the far field (factors relative to level 0).
  const std::vector<HeightLevel>& farField() const { return farField_; }
  // Where far-field rays run over level 0: along WGS 84 geodesics on a geographic raster,
  // straight in the grid (null) otherwise.
  const FarRayPaths* farRays() const { return farRays_.get(); }

  int tilesX(int level) const;
  int tilesY(int level) const;
  // The tile's samples: tile_size + 1 per side, fewer at the east and south edges.
  Window tileWindow(int level, int x, int y) const;
  // 1 as loaded, one more for every edit.
  std::uint64_t version() const { return version_.load(); }
  // A hash chained over the edits applied, 0 for none.
  std::uint64_t editDigest() const { return digest_.load(); }
  // Over the valid samples of the finest held level; 0 when none is valid (hasHeights()).
  double minHeight() const { return minHeight_.load(); }
  double maxHeight() const { return maxHeight_.load(); }
  bool hasHeights() const { return hasHeights_.load(); }

  // Edits change held levels in place: readers of a held level of an in-memory terrain hold
  // this shared (heights() does so itself), applyEdit needs it exclusively.
  WriterFirstMutex& editMutex() const { return editMutex_; }
  // In-memory terrains: applies `edit` to level 0, rebuilds the coarser levels from it and
  // bumps the version. Returns the changed samples of every level (empty where none changed).
  // The caller holds editMutex() exclusively. Throws InvalidInput for a bad edit or a
  // windowed terrain (read-only: it is served from its raster).
  std::vector<SampleRect> applyEdit(const HeightEdit& edit);
  // A hash of the held levels as loaded (heights, voids, cell sizes): windowed tiles read
  // their far field from these, so it is part of their cache keys. 0 for in-memory terrains,
  // whose keys hash the whole level they are computed from.
  std::uint64_t heldLevelsDigest() const { return heldDigest_; }
  // Meridian convergence at the centre (degrees): grid azimuth = true azimuth - this.
  double convergenceDeg() const { return convergenceDeg_; }
  // In-memory terrains: a copy under another name whose level 0 is `heights` (width x height
  // of level 0, NaN for voids) and whose coarser levels are halved from it, with this
  // terrain's georeference and options, labelled with `version` and `digest`: those of the
  // heights it was made from, read with them under editMutex() (void_fill's filled terrains).
  std::unique_ptr<ServedTerrain> withHeights(std::string name, std::vector<float> heights,
                                             std::uint64_t version, std::uint64_t digest) const;
  // Windowed terrains: where the held levels came from.
  CoarseSource coarseSource() const { return coarseSource_; }

 private:
  void finish();  // shapes of the held levels, far field, height range, convergence
  void measureHeights();  // min and max over the finest held level
  std::string name_, description_;
  geo::Georeference georef_;
  TerrainOptions options_;
  std::shared_ptr<const geo::RasterSource> raster_;  // null: in memory
  std::vector<LevelShape> shapes_;
  int firstHeld_ = 0;
  std::vector<Heightfield> held_;  // levels firstHeld_, firstHeld_ + 1, ...
  std::vector<HeightLevel> farField_;
  std::unique_ptr<const FarRayPaths> farRays_;
  std::atomic<double> minHeight_{0}, maxHeight_{0};
  std::atomic<bool> hasHeights_{true};
  double convergenceDeg_ = 0;
  bool wraps_ = false;  // geo::wrapsEastWest
  std::uint64_t heldDigest_ = 0;
  CoarseSource coarseSource_ = CoarseSource::kHalved;
  std::atomic<std::uint64_t> version_{1}, digest_{0};
  mutable WriterFirstMutex editMutex_;
};

// The embedded procedural terrain as a served terrain named `name` (a local grid in metres).
std::unique_ptr<ServedTerrain> makeDemoTerrain(const std::string& name, const TerrainSpec& spec,
                                               const TerrainOptions& options);

}  // namespace terralux::service
