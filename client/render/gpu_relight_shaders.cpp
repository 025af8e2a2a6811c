// The GLSL of the GPU relight (gpu_relight.h): its three passes and the full-screen triangle
// they are drawn on.
#include "gpu_relight_shaders.h"

namespace terralux::render::relight_shaders {

// One triangle over the whole viewport; fragment (x, y) is tile sample (x, y), row 0 north.
const char* const kFullScreen = R"(#version 330 core
void main() {
  gl_Position = vec4(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0, 0.0, 1.0);
}
)";

// Sun and sky per texel; the sky view factor (from the normals texture) passed on in alpha.
const char* const kDirect = R"(#version 330 core
uniform sampler2DArray horizons;   // raw horizon angle (radians) of direction k in layer k
uniform sampler2DArray effective;  // max(raw, tangent plane, 0) of direction k (radians)
uniform sampler2D normals;         // unit normal (x east, y north, z up), sky view factor
uniform sampler2D skyTable;        // entries x 2D: row k F_k(h), row D + k G_k(h) (GetSkyTable)
uniform int directions;
uniform int entries;
uniform float sinAzimuth[64];      // of direction k's grid azimuth
uniform float cosAzimuth[64];
uniform vec3 sunDirection;         // grid frame
uniform float sunAzimuth;          // the sun's place among the directions: grid azimuth less
                                   // direction 0's (radians)
uniform float sunElevation;
uniform float sunRadius;
uniform vec3 dni;
uniform bool sunOn;
uniform bool skyOn;
uniform bool shadowsOn;
out vec4 result;
const float PI = 3.14159265358979;
const float HALF_PI = 1.57079632679490;

// Area of the sun's disc above a straight horizon edge (docs/design.md, "Sun").
float visibleFraction(float e, float h, float r) {
  float x = clamp((e - h) / r, -1.0, 1.0);
  return 0.5 + (x * sqrt(1.0 - x * x) + asin(x)) / PI;
}

void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 n = texelFetch(normals, p, 0);
  if (n.a < 0.0) {  // a void (sky view factor -1): marked by alpha -1
    result = vec4(0.0, 0.0, 0.0, -1.0);
    return;
  }
  vec3 e = vec3(0.0);
  if (sunOn) {
    float c = max(0.0, dot(n.xyz, sunDirection));
    if (c > 0.0) {
      float v = 1.0;
      if (shadowsOn) {
        // The horizon at the sun's azimuth, between the two neighbouring directions.
        float u = mod(sunAzimuth, 2.0 * PI) * float(directions) / (2.0 * PI);
        int k0 = int(u) % directions;
        int k1 = (k0 + 1) % directions;
        float h0 = texelFetch(horizons, ivec3(p, k0), 0).r;
        float h1 = texelFetch(horizons, ivec3(p, k1), 0).r;
        v = visibleFraction(sunElevation, h0 + (u - floor(u)) * (h1 - h0), sunRadius);
      }
      e += dni * (c * v);
    }
  }
  // Per sector the sky above the effective horizon, from the table (linear between entries).
  vec3 sky = vec3(0.0);
  if (skyOn) {
    float scale = float(entries - 1) / HALF_PI;
    for (int k = 0; k < directions; ++k) {
      float a = n.x * sinAzimuth[k] + n.y * cosAzimuth[k];
      float u = texelFetch(effective, ivec3(p, k), 0).r * scale;
      vec2 f = vec2((u + 0.5) / float(entries), (float(k) + 0.5) / float(2 * directions));
      sky += a * texture(skyTable, f).rgb + n.z * texture(skyTable, f + vec2(0.0, 0.5)).rgb;
    }
  }
  result = vec4(e + max(sky, vec3(0.0)), n.a);
}
)";

// Neighbourhood interreflection, first half of the box: sums along the row (count in alpha)
// over valid texels, reaching into the tiles west and east (neighbours share their edge
// column), as the server's window reaches over the level.
const char* const kRows = R"(#version 330 core
uniform sampler2D direct;
uniform sampler2D west;
uniform sampler2D east;
uniform bool hasWest;
uniform bool hasEast;
uniform int radius;
out vec4 result;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  int w = textureSize(direct, 0).x;
  vec4 s = vec4(0.0);
  for (int x = p.x - radius; x <= p.x + radius; ++x) {
    vec4 d;
    if (x < 0) {
      if (!hasWest) continue;
      d = texelFetch(west, ivec2(textureSize(west, 0).x - 1 + x, p.y), 0);
    } else if (x >= w) {
      int xe = x - (w - 1);
      if (!hasEast || xe >= textureSize(east, 0).x) continue;
      d = texelFetch(east, ivec2(xe, p.y), 0);
    } else {
      d = texelFetch(direct, ivec2(x, p.y), 0);
    }
    if (d.a >= 0.0) s += vec4(d.rgb, 1.0);  // alpha < 0: a void, which contributes nothing
  }
  result = s;
}
)";

// The interreflection form on the direct light: neighbourhood (the box's second half, down
// the column and into the tiles north and south), local, or none.
const char* const kFinal = R"(#version 330 core
uniform sampler2D direct;
uniform sampler2D rows;
uniform sampler2D north;
uniform sampler2D south;
uniform bool hasNorth;
uniform bool hasSouth;
uniform int mode;  // 1 none, 2 neighbourhood, 3 local (the proto's Interreflection)
uniform int radius;
uniform vec3 albedo;
out vec4 result;
void main() {
  ivec2 p = ivec2(gl_FragCoord.xy);
  vec4 d = texelFetch(direct, p, 0);
  if (d.a < 0.0) {  // a void
    result = vec4(0.0);
    return;
  }
  vec3 e = d.rgb;
  float seen = 1.0 - d.a;  // the fraction of the view that is terrain
  if (mode == 2) {
    int h = textureSize(rows, 0).y;
    vec4 s = vec4(0.0);
    for (int y = p.y - radius; y <= p.y + radius; ++y) {
      if (y < 0) {
        if (hasNorth) s += texelFetch(north, ivec2(p.x, textureSize(north, 0).y - 1 + y), 0);
      } else if (y >= h) {
        int ys = y - (h - 1);
        if (hasSouth && ys < textureSize(south, 0).y) s += texelFetch(south, ivec2(p.x, ys), 0);
      } else {
        s += texelFetch(rows, ivec2(p.x, y), 0);
      }
    }
    e += albedo * (s.rgb / max(s.a, 1.0)) * seen;
  } else if (mode == 3) {
    e /= vec3(1.0) - albedo * seen;
  }
  result = vec4(e, 1.0);
}
)";

}  // namespace terralux::render::relight_shaders
