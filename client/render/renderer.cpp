#include "renderer.h"

#include <epoxy/gl.h>

#include <cmath>
#include <string>

#include "gl_program.h"
#include "palette.h"
#include "terrain_mesh.h"
#include "tone_map.h"

namespace terralux::render {

namespace {

// The GLSL twin of tone_map.h: tone map 1 - exp(-x * exposure), sRGB decode and encode.
const char* kVertexShader = R"(#version 330 core
layout(location = 0) in vec3 position;
layout(location = 1) in vec2 uv;
uniform mat4 mvp;
uniform vec2 worldOffset;   // the tile's origin, for a detail texture continuous over tiles
uniform float detailPeriod;
out vec2 vUv;
out vec2 vDetail;
void main() {
  vUv = uv;
  vDetail = (position.xy + worldOffset) / detailPeriod;
  gl_Position = mvp * vec4(position, 1.0);
}
)";

const char* kFragmentShader = R"(#version 330 core
in vec2 vUv;
in vec2 vDetail;
uniform sampler2D colourTex;  // unit 0: sRGB colour
uniform sampler2D lightTex;   // unit 1: linear irradiance (HDR)
uniform sampler2D detailTex;  // unit 2: tiling detail, mean 0.5
uniform float exposure;
uniform float detailStrength;
out vec4 fragColour;
vec3 decode(vec3 c) { return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), step(0.04045, c)); }
vec3 encode(vec3 v) {
  v = clamp(v, 0.0, 1.0);
  return mix(12.92 * v, 1.055 * pow(v, vec3(1.0 / 2.4)) - 0.055, step(0.0031308, v));
}
void main() {
  vec3 colour = decode(texture(colourTex, vUv).rgb);
  vec3 light = 1.0 - exp(-max(texture(lightTex, vUv).rgb, 0.0) * exposure);
  float detail = mix(1.0, 2.0 * texture(detailTex, vDetail).r, detailStrength);
  fragColour = vec4(encode(colour * light * detail), 1.0);
}
)";

unsigned texture2d(GLint internal, int w, int h, GLenum format, GLenum type, const void* data,
                   GLint wrap, bool mipmaps) {
  unsigned t = 0;
  glGenTextures(1, &t);
  glBindTexture(GL_TEXTURE_2D, t);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, internal, w, h, 0, format, type, data);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, wrap);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER,
                  mipmaps ? GL_LINEAR_MIPMAP_LINEAR : GL_LINEAR);
  if (mipmaps) glGenerateMipmap(GL_TEXTURE_2D);
  return t;
}

}  // namespace

std::vector<std::uint8_t> toneMappedLightmap(const std::vector<float>& rgb, float exposure) {
  std::vector<std::uint8_t> out(rgb.size());
  for (std::size_t i = 0; i < rgb.size(); ++i) out[i] = toByte(srgbEncode(toneMap(rgb[i], exposure)));
  return out;
}

Renderer::Renderer(const RenderSettings& settings) : settings_(settings) {
  if (!settings_.fixed_function) {
    program_ = linkProgram(kVertexShader, kFragmentShader);
    glUseProgram(program_);
    glUniform1i(glGetUniformLocation(program_, "colourTex"), 0);
    glUniform1i(glGetUniformLocation(program_, "lightTex"), 1);
    glUniform1i(glGetUniformLocation(program_, "detailTex"), 2);
    uMvp_ = glGetUniformLocation(program_, "mvp");
    uOffset_ = glGetUniformLocation(program_, "worldOffset");
    uPeriod_ = glGetUniformLocation(program_, "detailPeriod");
    uExposure_ = glGetUniformLocation(program_, "exposure");
    uDetailStrength_ = glGetUniformLocation(program_, "detailStrength");
  }
  std::vector<std::uint8_t> detail = detailTexture(256);
  if (settings_.fixed_function) {
    // GL_MODULATE at RGB_SCALE 2 cannot weaken the texture, so weaken it here.
    for (auto& d : detail)
      d = static_cast<std::uint8_t>(std::lround(128 + (d - 128) * settings_.detail_strength));
    std::vector<std::uint8_t> rgb(detail.size() * 3);
    for (std::size_t i = 0; i < detail.size(); ++i) rgb[3 * i] = rgb[3 * i + 1] = rgb[3 * i + 2] = detail[i];
    detail_ = texture2d(GL_RGB8, 256, 256, GL_RGB, GL_UNSIGNED_BYTE, rgb.data(), GL_REPEAT, true);
  } else {
    detail_ = texture2d(GL_R8, 256, 256, GL_RED, GL_UNSIGNED_BYTE, detail.data(), GL_REPEAT, true);
  }
}

Renderer::~Renderer() {
  for (auto& [key, t] : tiles_) release(t);
  glDeleteTextures(1, &detail_);
  if (program_) glDeleteProgram(program_);
}

void Renderer::release(GpuTile& t) {
  glDeleteVertexArrays(1, &t.vao);
  glDeleteBuffers(1, &t.vbo);
  glDeleteBuffers(1, &t.ibo);
  glDeleteTextures(1, &t.colour);
  glDeleteTextures(1, &t.light);
  t = {};
}

void Renderer::setTile(const TileData& tile) {
  removeTile(tile.key);
  GpuTile t;
  t.width = tile.width;
  t.height = tile.height;
  t.origin_x = tile.origin_x;
  t.origin_y = tile.origin_y;
  const float skirt = settings_.skirt_depth >= 0
                          ? settings_.skirt_depth
                          : static_cast<float>(std::max(10.0, 0.1 * (settings_.max_height -
                                                                     settings_.min_height)));
  const TerrainMesh mesh = buildMesh(tile, skirt);
  t.indexCount = static_cast<int>(mesh.indices.size());
  glGenVertexArrays(1, &t.vao);
  glBindVertexArray(t.vao);
  glGenBuffers(1, &t.vbo);
  glBindBuffer(GL_ARRAY_BUFFER, t.vbo);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh.vertices.size() * sizeof(MeshVertex)),
               mesh.vertices.data(), GL_STATIC_DRAW);
  glGenBuffers(1, &t.ibo);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, t.ibo);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER,
               static_cast<GLsizeiptr>(mesh.indices.size() * sizeof(std::uint32_t)),
               mesh.indices.data(), GL_STATIC_DRAW);
  const auto stride = static_cast<GLsizei>(sizeof(MeshVertex));
  const auto* uvOffset = reinterpret_cast<const void*>(offsetof(MeshVertex, u));
  if (!settings_.fixed_function) {
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, stride, nullptr);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride, uvOffset);
  } else {
    // Client arrays in the VAO: positions, the tile's uv on units 0 and 1, and the position
    // again on unit 2 (scaled by unit 2's texture matrix into detail coordinates).
    glEnableClientState(GL_VERTEX_ARRAY);
    glVertexPointer(3, GL_FLOAT, stride, nullptr);
    for (int unit = 0; unit < 3; ++unit) {
      glClientActiveTexture(GL_TEXTURE0 + unit);
      glEnableClientState(GL_TEXTURE_COORD_ARRAY);
      glTexCoordPointer(2, GL_FLOAT, stride, unit < 2 ? uvOffset : nullptr);
    }
    glClientActiveTexture(GL_TEXTURE0);
  }
  glBindVertexArray(0);
  const std::vector<std::uint8_t> colour =
      tile.colour.empty() ? hypsometricColour(tile, settings_.min_height, settings_.max_height)
                          : tile.colour;
  t.colour = texture2d(GL_RGB8, tile.width, tile.height, GL_RGB, GL_UNSIGNED_BYTE, colour.data(),
                       GL_CLAMP_TO_EDGE, false);
  uploadLightmap(t, tile.lightmap.empty()
                        ? std::vector<float>(static_cast<std::size_t>(tile.width) * tile.height * 3)
                        : tile.lightmap);
  tiles_.emplace(tile.key, t);
}

void Renderer::uploadLightmap(GpuTile& t, const std::vector<float>& rgb) {
  if (rgb.size() != static_cast<std::size_t>(t.width) * t.height * 3)
    throw GlError("lightmap size does not match the tile");
  if (t.light) glDeleteTextures(1, &t.light);
  if (settings_.fixed_function) {
    const auto bytes = toneMappedLightmap(rgb, settings_.exposure);
    t.light = texture2d(GL_RGB8, t.width, t.height, GL_RGB, GL_UNSIGNED_BYTE, bytes.data(),
                        GL_CLAMP_TO_EDGE, false);
  } else {
    t.light = texture2d(GL_RGB16F, t.width, t.height, GL_RGB, GL_FLOAT, rgb.data(),
                        GL_CLAMP_TO_EDGE, false);
  }
}

bool Renderer::useLightTexture(const TileKey& key, unsigned texture) {
  auto it = tiles_.find(key);
  if (it == tiles_.end()) return false;
  it->second.external = texture;
  return true;
}

bool Renderer::setLightmap(const TileKey& key, const std::vector<float>& rgb) {
  auto it = tiles_.find(key);
  if (it == tiles_.end()) return false;
  uploadLightmap(it->second, rgb);
  return true;
}

void Renderer::removeTile(const TileKey& key) {
  auto it = tiles_.find(key);
  if (it == tiles_.end()) return;
  release(it->second);
  tiles_.erase(it);
}

void Renderer::draw(const Mat4& viewProjection, double ref_x, double ref_y,
                    const std::vector<TileKey>& which) {
  const auto& bg = settings_.background;
  glClearColor(bg[0], bg[1], bg[2], 1);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  glEnable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  if (!settings_.fixed_function) {
    glUseProgram(program_);
    glUniform1f(uPeriod_, settings_.detail_period);
    glUniform1f(uExposure_, settings_.exposure);
    glUniform1f(uDetailStrength_, settings_.detail_strength);
  } else {
    // Unit 0 replaces with the colour, unit 1 modulates by the lightmap, unit 2 by twice the
    // detail texture (its mean is 0.5): the seed's one-pass multitexture.
    glActiveTexture(GL_TEXTURE0);
    glEnable(GL_TEXTURE_2D);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    glActiveTexture(GL_TEXTURE1);
    glEnable(GL_TEXTURE_2D);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    glActiveTexture(GL_TEXTURE2);
    if (settings_.detail_strength > 0) {
      glEnable(GL_TEXTURE_2D);
      glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_COMBINE);
      glTexEnvi(GL_TEXTURE_ENV, GL_COMBINE_RGB, GL_MODULATE);
      glTexEnvi(GL_TEXTURE_ENV, GL_SOURCE0_RGB, GL_PREVIOUS);
      glTexEnvi(GL_TEXTURE_ENV, GL_SOURCE1_RGB, GL_TEXTURE);
      glTexEnvf(GL_TEXTURE_ENV, GL_RGB_SCALE, 2.0f);
    } else {
      glDisable(GL_TEXTURE_2D);
    }
    glActiveTexture(GL_TEXTURE0);
  }
  glActiveTexture(GL_TEXTURE2);
  glBindTexture(GL_TEXTURE_2D, detail_);
  if (which.empty()) {
    for (const auto& [key, t] : tiles_) drawTile(t, viewProjection, ref_x, ref_y);
  } else {
    for (const TileKey& k : which) {
      auto it = tiles_.find(k);
      if (it != tiles_.end()) drawTile(it->second, viewProjection, ref_x, ref_y);
    }
  }
  glBindVertexArray(0);
  if (settings_.fixed_function)
    for (int unit = 2; unit >= 0; --unit) {
      glActiveTexture(GL_TEXTURE0 + unit);
      glDisable(GL_TEXTURE_2D);
    }
}

void Renderer::drawTile(const GpuTile& t, const Mat4& viewProjection, double ref_x,
                        double ref_y) {
  const Mat4 mvp = multiply(viewProjection, translation(t.origin_x - ref_x, t.origin_y - ref_y, 0));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, t.colour);
  glActiveTexture(GL_TEXTURE1);
  glBindTexture(GL_TEXTURE_2D, t.external ? t.external : t.light);
  if (!settings_.fixed_function) {
    glUniformMatrix4fv(uMvp_, 1, GL_FALSE, mvp.data());
    glUniform2f(uOffset_, static_cast<float>(std::fmod(t.origin_x, 1e4 * settings_.detail_period)),
                static_cast<float>(std::fmod(t.origin_y, 1e4 * settings_.detail_period)));
  } else {
    glMatrixMode(GL_PROJECTION);
    glLoadMatrixf(mvp.data());
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glActiveTexture(GL_TEXTURE2);
    glMatrixMode(GL_TEXTURE);
    glLoadIdentity();
    glScalef(1 / settings_.detail_period, 1 / settings_.detail_period, 1);
    glTranslatef(static_cast<float>(std::fmod(t.origin_x, 1e4 * settings_.detail_period)),
                 static_cast<float>(std::fmod(t.origin_y, 1e4 * settings_.detail_period)), 0);
    glMatrixMode(GL_MODELVIEW);
  }
  glBindVertexArray(t.vao);
  glDrawElements(GL_TRIANGLES, t.indexCount, GL_UNSIGNED_INT, nullptr);
}

}  // namespace terralux::render
