// The multitexture terrain renderer: per tile a mesh with skirts and, in one pass, texture
// unit 0 the colour, unit 1 the server's lightmap, unit 2 a tiling detail texture.
// Two paths: a GLSL program (OpenGL 3.3 core; the lightmap tone-mapped on the GPU from
// linear HDR) and the seed's fixed-function path (compatibility profile, GL_MODULATE of
// 8-bit textures; the lightmap tone-mapped on the CPU).
#pragma once

#include <array>
#include <map>
#include <vector>

#include "camera.h"
#include "gl_context.h"
#include "tile_data.h"

namespace terralux::render {

struct RenderSettings {
  bool fixed_function = false;
  float exposure = 1.0f / 400;  // multiplies irradiance (W/m^2) before tone mapping
  float detail_strength = 0.35f;  // 0: no detail texture
  float detail_period = 90;       // metres per repeat of the detail texture
  float skirt_depth = -1;         // metres; < 0: from the terrain's relief; 0: no skirts
  std::array<float, 3> background = {0.55f, 0.68f, 0.85f};
  double min_height = 0, max_height = 1000;  // the terrain's, for the palette and skirts
};

class Renderer {
 public:
  // Needs a current context of the profile the path needs (kCore33 or kCompatibility).
  explicit Renderer(const RenderSettings& settings);
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  RenderSettings& settings() { return settings_; }
  // Uploads (or replaces) a tile: mesh, colour (the palette when tile.colour is empty) and
  // lightmap (black when tile.lightmap is empty).
  void setTile(const TileData& tile);
  // Replaces a tile's lightmap only (a new time of day); false if the tile is not there.
  bool setLightmap(const TileKey& key, const std::vector<float>& rgb);
  // Draws the tile with `texture` (linear irradiance, owned by the caller, such as GpuRelight's)
  // instead of its lightmap; 0 goes back to the lightmap. False if the tile is not there.
  bool useLightTexture(const TileKey& key, unsigned texture);
  void removeTile(const TileKey& key);
  bool has(const TileKey& key) const { return tiles_.count(key) != 0; }
  std::size_t tileCount() const { return tiles_.size(); }

  // Clears to the background and draws `which` (all tiles when empty). viewProjection maps
  // world coordinates minus (ref_x, ref_y, 0) to clip space.
  void draw(const Mat4& viewProjection, double ref_x, double ref_y,
            const std::vector<TileKey>& which = {});

 private:
  struct GpuTile {
    unsigned vao = 0, vbo = 0, ibo = 0, colour = 0, light = 0;
    unsigned external = 0;  // a light texture owned elsewhere, drawn instead of `light`
    int indexCount = 0, width = 0, height = 0;
    double origin_x = 0, origin_y = 0;
  };
  void uploadLightmap(GpuTile& t, const std::vector<float>& rgb);
  void drawTile(const GpuTile& t, const Mat4& viewProjection, double ref_x, double ref_y);
  void release(GpuTile& t);

  RenderSettings settings_;
  unsigned program_ = 0, detail_ = 0;
  int uMvp_ = -1, uOffset_ = -1, uPeriod_ = -1, uExposure_ = -1, uDetailStrength_ = -1;
  std::map<TileKey, GpuTile> tiles_;
};

// 8-bit sRGB of a linear lightmap, tone-mapped as the shader does (for the fixed-function
// path and for tests).
std::vector<std::uint8_t> toneMappedLightmap(const std::vector<float>& rgb, float exposure);

}  // namespace terralux::render
