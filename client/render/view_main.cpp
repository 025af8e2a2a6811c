// terralux-view: renders a terrain as terralux-server lights it (its lightmaps, or relit on
// this GPU from its horizons with --gpu-relight). A GLFW window with a fly camera, or
// --snapshot: one frame, headless through EGL, once every visible tile arrived.
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <thread>

#include "client_lighting.h"
#include "colour_image.h"
#include "gl_context.h"
#include "palette.h"
#include "png_writer.h"
#include "renderer.h"
#include "tile_streamer.h"
#include "iso8601.h"
#include "lighting_names.h"
#include "options.h"

namespace {

using namespace terralux;
using namespace terralux::render;
using terralux::options::Option;
using terralux::options::Options;
using terralux::options::UsageError;
using Clock = std::chrono::steady_clock;

constexpr double kDeg = M_PI / 180;

// Every option, with its range: all are checked before the server is called.
const std::vector<Option>& specs() {
  static const std::vector<Option> s = client::withConnectionOptions({
      Option("server", "HOST:PORT", "terralux-server to fetch from (any gRPC target)"),
      Option("terrain", "NAME", "terrain to view (default: the server's first)"),
      Option("snapshot", "FILE.png", "headless: render one frame once all visible tiles arrived"),
      Option("size", "WxH", "picture or window size in pixels")
          .list({{"width", 16, 8192, false, true}, {"height", 16, 8192, false, true}})
          .separatedBy('x').byDefault("1024x640"),
      Option("camera", "X,Y,Z,YAW,PITCH", "eye in world metres (x east, y north from the "
                                          "terrain's north-west corner), yaw from north and "
                                          "pitch in degrees")
          .list({{"x"}, {"y"}, {"z"}, {"yaw", -360, 360}, {"pitch", -90, 90}}),
      Option("time", "ISO8601", "UTC time of day for the sun (default: --sun)"),
      Option("lat", "DEG", "latitude for --time on terrains without a CRS (with --lon)")
          .number(-90, 90),
      Option("lon", "DEG", "longitude for --time on terrains without a CRS (with --lat)")
          .number(-180, 360, false, true),
      Option("sun", "AZ,EL", "sun azimuth and elevation in degrees (default 135,30)")
          .list({{"azimuth"}, {"elevation", -90, 90}}),
      Option("no-sun", "", "sky light only (an overcast look)"),
      Option("no-sky", "", "sun only: shadows are black"),
      Option("no-shadows", "", "the sun lights every texel facing it"),
      Option("sun-horizon", "KIND", "the server's lightmaps: the sun's horizon own (swept at "
                                    "its azimuth) or interpolated (as --gpu-relight does)")
          .choice("sun horizon", client::sunHorizonNames())
          .byDefault("own"),
      Option("sky", "MODEL", "sky model").choice("sky model", client::skyNames())
          .byDefault("clear"),
      Option("interreflection", "MODE", "interreflection")
          .choice("interreflection", client::interreflectionNames()).byDefault("neighbourhood"),
      Option("colour", "IMAGE", "colour from an image covering the terrain (orthophoto, any GDAL "
                                "raster; default: a hypsometric palette)"),
      Option("void-fill", "DIST", "draw voids as ground filled from the samples within DIST "
                                  "samples (as gdal_fillnodata.py -md), lit as such; 0: as the "
                                  "server's voids (held-in-memory terrains fill)")
          .number(0, 10000).byDefault(100),
      Option("show-voids", "", "tint the terrain where its data has voids, filled or not"),
      Option("gpu-relight", "", "relight on this GPU from each tile's horizons (fetched once) and "
                                "the service's sky tables: the time of day needs no server call"),
      Option("fixed-function", "", "the seed's fixed-function multitexture path (compatibility GL)"),
      Option("exposure", "E", "multiplies irradiance before tone mapping")
          .number(0, 1e6, true).byDefault(v1::kDefaultExposure),
      Option("detail", "S", "detail texture strength, 0 = off").number(0, 1).byDefault(0.35),
      Option("lod", "F", "refine tiles nearer than F times their size")
          .number(0, 1000, true).byDefault(1.5),
      Option("max-tiles", "N", "at most N tiles in view").integer(1, 1 << 16).byDefault(256),
      Option("frames", "N", "snapshot: draw N frames and print the frame rate (default 1); "
                            "window: stop after N (default: when closed)")
          .integer(0, 1 << 24),
      Option("measure-relight", "", "snapshot: advance the time 1 h (or the sun 15 degrees) and "
                                    "print how long the relit picture took"),
      Option("speed", "F", "window: simulated seconds per second for the time of day")
          .number(0, 1e7).byDefault(600),
      Option("timeout", "S", "give up waiting for tiles after S seconds")
          .number(0, 86400, true).byDefault(300),
      Option("help", "", "show this help"),
  });
  return s;
}

constexpr const char* kUsage =
    "usage: terralux-view --server HOST:PORT [--terrain NAME] [--snapshot out.png] [options]\n"
    "keys (window): W/S/A/D move, R/F up/down, arrows turn, [ ] time of day -/+ 30 min,\n"
    "               P pause time, 1 sun, 2 sky, 3 interreflection, 4 shadows, Esc quit\n";

struct Lighting {
  v1::LightingParameters params;
  bool byTime = false;
  double unixSeconds = 0;  // when byTime
  double azimuth = 135, elevation = 30;
};


double parseIso(const std::string& text) {
  try {
    return options::parseIso8601(text);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--time: ") + e.what());
  }
}

void applyLighting(Lighting& l) {
  if (l.byTime) {
    l.params.clear_sun();
    l.params.set_time(options::formatIso8601(l.unixSeconds));
  } else {
    l.params.clear_time();
    l.params.mutable_sun()->set_azimuth_deg(std::fmod(l.azimuth + 360, 360));
    l.params.mutable_sun()->set_elevation_deg(l.elevation);
  }
}

Lighting lightingFrom(const Options& o) {
  Lighting l;
  if (o.has("time")) {
    l.byTime = true;
    l.unixSeconds = parseIso(o.required("time"));
    // Only when given: the API reads (0, 0) as "not given", and the server then says that a
    // terrain without a CRS needs a place for a time.
    if (o.has("lat") != o.has("lon")) throw UsageError("--lat and --lon go together");
    if (o.has("lat")) {
      l.params.set_latitude_deg(o.number("lat"));
      l.params.set_longitude_deg(o.number("lon"));
    }
  } else if (o.has("sun")) {
    const auto s = o.numbers("sun");
    l.azimuth = s[0];
    l.elevation = s[1];
  }
  l.params.set_disable_sun(o.has("no-sun"));
  l.params.set_disable_sky(o.has("no-sky"));
  l.params.set_disable_shadows(o.has("no-shadows"));
  l.params.set_sun_horizon(client::sunHorizonFromName(o.text("sun-horizon")));
  l.params.set_sky(client::skyFromName(o.text("sky")));
  l.params.set_interreflection(client::interreflectionFromName(o.text("interreflection")));
  applyLighting(l);
  return l;
}

// The default eye: south of the terrain's centre, high enough to see all of it.
FlyCamera defaultCamera(const v1::TerrainInfo& t) {
  FlyCamera c;
  const double w = (t.width() - 1) * t.cell_size_x(), h = (t.height() - 1) * t.cell_size_y();
  c.x = w / 2;
  c.y = -h * 1.05;
  c.z = t.max_height() + 0.45 * std::max(w, h);
  c.yaw = 0;
  c.pitch = -32 * kDeg;
  return c;
}

Mat4 viewProjection(const FlyCamera& c, int width, int height, double& refX, double& refY) {
  refX = std::round(c.x);
  refY = std::round(c.y);
  return multiply(perspective(c.fovy, double(width) / height, 5.0, 2e6), c.view(refX, refY));
}

std::vector<TileKey> tilesInView(const Options& o, const v1::TerrainInfo& info,
                                 const FlyCamera& camera) {
  return selectTiles(info, camera, o.number("lod"), static_cast<std::size_t>(o.integer("max-tiles")));
}

const ColourImage* gColour = nullptr;  // --colour, when given

ClientLighting* gGpu = nullptr;  // --gpu-relight, once its context is current

// --show-voids: voids tinted over the colour (its palette spans these heights).
struct VoidTint {
  bool on = false;
  double minHeight = 0, maxHeight = 0;
} gVoidTint;

void tintVoids(TileData& d) {
  if (d.voids.size() != d.heights.size()) return;
  if (d.colour.empty()) d.colour = hypsometricColour(d, gVoidTint.minHeight, gVoidTint.maxHeight);
  constexpr std::uint8_t kTint[3] = {235, 40, 200};  // magenta: no ground colour is
  for (std::size_t i = 0; i < d.voids.size(); ++i)
    if (d.voids[i])
      for (int c = 0; c < 3; ++c)
        d.colour[i * 3 + c] = static_cast<std::uint8_t>((d.colour[i * 3 + c] + 3 * kTint[c]) / 4);
}

// --void-fill: the fill the tiles come with (none where the terrain cannot be filled).
v1::VoidFill voidFillFor(const Options& o, const v1::TerrainInfo& info) {
  v1::VoidFill f;
  if (o.number("void-fill") > 0 && info.fills_voids()) {
    f.set_mode(v1::VOID_FILL_INTERPOLATE);
    f.set_max_distance(o.number("void-fill"));
  }
  return f;
}

// Where the lighting is along its series: UTC seconds, or the sun's azimuth without --time.
double position(const Lighting& l) { return l.byTime ? l.unixSeconds : l.azimuth; }

// Moves what arrived into the renderer; returns how many tiles changed.
int upload(TileStreamer& streamer, Renderer& renderer) {
  int n = 0;
  for (TileData& d : streamer.takeReady()) {
    if (!d.heights.empty() && gColour) d.colour = gColour->colourFor(d);
    if (!d.heights.empty() && gVoidTint.on) tintVoids(d);
    if (!d.heights.empty()) renderer.setTile(d);
    else renderer.setLightmap(d.key, d.lightmap);
    if (gGpu) gGpu->addTile(d, renderer);
    ++n;
  }
  return n;
}

TileStreamer::Source sourceFor(const Options& o) {
  return o.has("gpu-relight") ? TileStreamer::Source::kHorizons : TileStreamer::Source::kLightmaps;
}

std::unique_ptr<ClientLighting> clientLighting(const Options& o, const client::Connection& c,
                                               const v1::TerrainInfo& info, const Lighting& l) {
  if (!o.has("gpu-relight")) return nullptr;
  auto g = std::make_unique<ClientLighting>(o.required("server"), c, info.name(), l.params, l.byTime);
  gGpu = g.get();
  return g;
}

// Waits (uploading as tiles come) until every wanted tile has the current lighting.
void waitSettled(TileStreamer& streamer, Renderer& renderer, double timeout) {
  const auto t0 = Clock::now();
  for (;;) {
    upload(streamer, renderer);
    if (streamer.settled()) return;
    // A refused request is final: the server's message, at once, instead of waiting it out.
    if (const std::string refusal = streamer.refusal(); !refusal.empty())
      throw std::runtime_error("the server refused the request: " + refusal);
    if (std::chrono::duration<double>(Clock::now() - t0).count() > timeout) {
      char within[64];
      std::snprintf(within, sizeof within, "tiles did not arrive within %g s", timeout);
      if (!streamer.client().answering(std::chrono::milliseconds(500)))
        throw std::runtime_error("the server at " + streamer.client().target() +
                                 " stopped answering: " + within);
      throw std::runtime_error(within + (streamer.lastError().empty() ? "" : ": " + streamer.lastError()));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

int runSnapshot(const Options& o, const client::Connection& connection,
                const v1::TerrainInfo& info, int width, int height, RenderSettings settings,
                Lighting lighting, FlyCamera camera) {
  const std::string out = o.required("snapshot");
  const double timeout = o.number("timeout");
  auto ctx = makeHeadlessContext(width, height, settings.fixed_function
                                                    ? GlProfile::kCompatibility
                                                    : GlProfile::kCore33);
  std::fprintf(stderr, "terralux-view: %s\n", GlContext::describe().c_str());
  Renderer renderer(settings);
  const auto gpu = clientLighting(o, connection, info, lighting);
  // Every call within --timeout of now, the whole snapshot too.
  const auto callTimeout = std::chrono::seconds(static_cast<long long>(std::ceil(timeout)));
  TileStreamer streamer(o.required("server"), connection, info, sourceFor(o), callTimeout,
                        voidFillFor(o, info));
  streamer.client().setDeadline(std::chrono::system_clock::now() + callTimeout);
  if (gpu) gpu->client().setDeadline(std::chrono::system_clock::now() + callTimeout);
  const auto tiles = tilesInView(o, info, camera);
  streamer.want(tiles);
  streamer.setLighting(lighting.params);
  const auto t0 = Clock::now();
  waitSettled(streamer, renderer, timeout);
  std::fprintf(stderr, "terralux-view: %zu tiles arrived in %.2f s\n", tiles.size(),
               std::chrono::duration<double>(Clock::now() - t0).count());
  double refX, refY;
  const Mat4 vp = viewProjection(camera, width, height, refX, refY);
  const int frames = static_cast<int>(std::max(1LL, o.integer("frames", 1)));
  const auto f0 = Clock::now();
  if (gpu) gpu->ensure(position(lighting));  // the sky tables, before the frames are timed
  for (int i = 0; i < frames; ++i) {
    // Every frame, as while the day runs: the cost of the GPU path.
    if (gpu) gpu->relight(position(lighting), lighting.params, tiles, true);
    ctx->bindFramebuffer();
    renderer.draw(vp, refX, refY, tiles);
    ctx->present();
  }
  const double frameSeconds = std::chrono::duration<double>(Clock::now() - f0).count() / frames;
  if (o.has("frames"))
    std::printf("{\"tiles\": %zu, \"frames\": %d, \"ms_per_frame\": %.2f, \"fps\": %.1f}\n",
                tiles.size(), frames, frameSeconds * 1000, 1 / frameSeconds);
  if (o.has("measure-relight")) {
    // A time-of-day change to the updated picture: request, relight on the server, upload,
    // draw.
    // With --gpu-relight: the next frame's relight pass, and no call (counted by the client
    // library: the streamer's and the sky tables').
    const long calls0 = streamer.calls() + (gpu ? gpu->calls() : 0);
    const auto r0 = Clock::now();
    if (lighting.byTime) lighting.unixSeconds += 3600;
    else lighting.azimuth += 15;
    applyLighting(lighting);
    if (gpu) {
      gpu->relight(position(lighting), lighting.params, tiles);
    } else {
      streamer.setLighting(lighting.params);
      waitSettled(streamer, renderer, timeout);
    }
    ctx->bindFramebuffer();
    renderer.draw(vp, refX, refY, tiles);
    ctx->present();
    const long calls = streamer.calls() + (gpu ? gpu->calls() : 0) - calls0;
    std::printf("{\"tiles\": %zu, \"relight_ms\": %.1f, \"rpcs\": %ld}\n", tiles.size(),
                std::chrono::duration<double>(Clock::now() - r0).count() * 1000, calls);
  }
  writePngRgb(out, width, height, ctx->readPixels());
  std::fprintf(stderr, "terralux-view: wrote %s\n", out.c_str());
  return 0;
}

int runWindow(const Options& o, const client::Connection& connection,
              const v1::TerrainInfo& info, int width, int height, RenderSettings settings,
              Lighting lighting, FlyCamera camera) {
  auto ctx = makeWindowContext(width, height, settings.fixed_function ? GlProfile::kCompatibility
                                                                      : GlProfile::kCore33,
                               "terralux-view: " + info.name());
  std::fprintf(stderr, "terralux-view: %s\n", GlContext::describe().c_str());
  Renderer renderer(settings);
  const auto gpu = clientLighting(o, connection, info, lighting);
  TileStreamer streamer(o.required("server"), connection, info, sourceFor(o),
                        std::chrono::seconds(120), voidFillFor(o, info));
  streamer.setLighting(lighting.params);
  GLFWwindow* win = ctx->window();
  const double speed = o.number("speed");
  const long long maxFrames = o.integer("frames", 0);  // 0: until closed (tests give a count)
  bool paused = !lighting.byTime;
  auto last = Clock::now();
  double sinceRelight = 0;
  bool keyDown[GLFW_KEY_LAST + 1] = {};
  auto pressed = [&](int key) {  // edge-triggered
    const bool down = glfwGetKey(win, key) == GLFW_PRESS;
    const bool edge = down && !keyDown[key];
    keyDown[key] = down;
    return edge;
  };
  int frames = 0;
  std::string shownRefusal;  // said once per refusal, on stderr and in the title
  const double terrainSize = std::max(info.width() * info.cell_size_x(), info.height() * info.cell_size_y());
  while (!ctx->shouldClose() && (maxFrames == 0 || frames < maxFrames)) {
    const auto now = Clock::now();
    const double dt = std::chrono::duration<double>(now - last).count();
    last = now;
    // Fly camera: speed grows with height above the terrain.
    const double move = dt * std::max(50.0, camera.z - info.min_height()) * 0.8;
    double fx, fy, fz;
    camera.forward(fx, fy, fz);
    auto key = [&](int k) { return glfwGetKey(win, k) == GLFW_PRESS; };
    if (key(GLFW_KEY_W)) camera.x += fx * move, camera.y += fy * move, camera.z += fz * move;
    if (key(GLFW_KEY_S)) camera.x -= fx * move, camera.y -= fy * move, camera.z -= fz * move;
    if (key(GLFW_KEY_D)) camera.x += std::cos(camera.yaw) * move, camera.y -= std::sin(camera.yaw) * move;
    if (key(GLFW_KEY_A)) camera.x -= std::cos(camera.yaw) * move, camera.y += std::sin(camera.yaw) * move;
    if (key(GLFW_KEY_R)) camera.z += move;
    if (key(GLFW_KEY_F)) camera.z -= move;
    if (key(GLFW_KEY_LEFT)) camera.yaw -= dt;
    if (key(GLFW_KEY_RIGHT)) camera.yaw += dt;
    if (key(GLFW_KEY_UP)) camera.pitch = std::min(1.5, camera.pitch + dt);
    if (key(GLFW_KEY_DOWN)) camera.pitch = std::max(-1.5, camera.pitch - dt);
    if (key(GLFW_KEY_ESCAPE)) glfwSetWindowShouldClose(win, GLFW_TRUE);
    bool relight = false;
    if (pressed(GLFW_KEY_LEFT_BRACKET)) lighting.unixSeconds -= 1800, lighting.azimuth -= 7.5, relight = true;
    if (pressed(GLFW_KEY_RIGHT_BRACKET)) lighting.unixSeconds += 1800, lighting.azimuth += 7.5, relight = true;
    if (pressed(GLFW_KEY_P)) paused = !paused;
    if (pressed(GLFW_KEY_1)) lighting.params.set_disable_sun(!lighting.params.disable_sun()), relight = true;
    if (pressed(GLFW_KEY_2)) lighting.params.set_disable_sky(!lighting.params.disable_sky()), relight = true;
    if (pressed(GLFW_KEY_3)) {
      lighting.params.set_interreflection(lighting.params.interreflection() == v1::INTERREFLECTION_NONE
                                              ? v1::INTERREFLECTION_NEIGHBOURHOOD
                                              : v1::INTERREFLECTION_NONE);
      relight = true;
    }
    if (pressed(GLFW_KEY_4)) lighting.params.set_disable_shadows(!lighting.params.disable_shadows()), relight = true;
    if (!paused && lighting.byTime) {
      lighting.unixSeconds += dt * speed;
      sinceRelight += dt;
      // The server's lightmaps every few seconds; the GPU relights every frame below.
      if (!gpu && sinceRelight > 2 && streamer.settled()) relight = true;
    }
    if (relight) {
      sinceRelight = 0;
      applyLighting(lighting);
      if (!gpu) streamer.setLighting(lighting.params);
    }
    streamer.want(tilesInView(o, info, camera));
    upload(streamer, renderer);
    if (const std::string refusal = streamer.refusal(); refusal != shownRefusal) {
      shownRefusal = refusal;
      if (!refusal.empty())
        std::fprintf(stderr, "terralux-view: the server refused the request: %s\n", refusal.c_str());
      glfwSetWindowTitle(win, ("terralux-view: " + info.name() +
                               (refusal.empty() ? "" : " - refused: " + refusal)).c_str());
    }
    const auto visible = tilesInView(o, info, camera);
    if (gpu) gpu->relight(position(lighting), lighting.params, visible);
    double refX, refY;
    const Mat4 vp = viewProjection(camera, ctx->width(), ctx->height(), refX, refY);
    ctx->bindFramebuffer();
    renderer.draw(vp, refX, refY, visible);
    ctx->present();
    ++frames;
    (void)terrainSize;
  }
  std::printf("{\"frames\": %d, \"tiles\": %zu}\n", frames, renderer.tileCount());
  return 0;
}

int run(const Options& o) {
  const std::vector<double> size = o.numbers("size");  // checked when the line was read
  const int width = static_cast<int>(size[0]), height = static_cast<int>(size[1]);
  if (o.has("gpu-relight") && o.has("fixed-function"))
    throw UsageError("--gpu-relight needs the GLSL path, not --fixed-function");
  const Lighting lighting = lightingFrom(o);  // --time parsed before the server is called
  const client::Connection connection = client::connectionFrom(o);  // its files read once
  const double timeout = o.number("timeout");
  client::Client c(o.required("server"), connection,
                   std::chrono::seconds(static_cast<long long>(std::ceil(std::min(60.0, timeout)))));
  c.connect();
  std::vector<v1::TerrainInfo> terrains;
  const grpc::Status s = c.listTerrains(terrains);
  if (!s.ok()) throw std::runtime_error("cannot list terrains: " + s.error_message());
  if (terrains.empty()) throw std::runtime_error("the server serves no terrain");
  v1::TerrainInfo info = terrains.front();
  if (o.has("terrain")) {
    bool found = false;
    for (const auto& t : terrains)
      if (t.name() == o.required("terrain")) info = t, found = true;
    if (!found) throw UsageError("--terrain: the server has no terrain '" + o.required("terrain") + "'");
  }
  // A terrain of voids only says NaN: the camera and palette take 0 (nothing to draw anyway).
  if (!std::isfinite(info.min_height()) || !std::isfinite(info.max_height())) {
    info.set_min_height(0);
    info.set_max_height(0);
  }
  RenderSettings settings;
  settings.fixed_function = o.has("fixed-function");
  settings.exposure = static_cast<float>(o.number("exposure"));
  settings.detail_strength = static_cast<float>(o.number("detail"));
  settings.min_height = info.min_height();
  settings.max_height = info.max_height();
  gVoidTint = {o.has("show-voids"), info.min_height(), info.max_height()};
  FlyCamera camera = defaultCamera(info);
  if (o.has("camera")) {
    const auto v = o.numbers("camera");
    camera.x = v[0];
    camera.y = v[1];
    camera.z = v[2];
    camera.yaw = v[3] * kDeg;
    camera.pitch = v[4] * kDeg;
  }
  std::unique_ptr<ColourImage> colour;
  if (o.has("colour")) {
    colour = std::make_unique<ColourImage>(o.required("colour"), info);
    gColour = colour.get();
  }
  if (o.has("snapshot"))
    return runSnapshot(o, connection, info, width, height, settings, lighting, camera);
  return runWindow(o, connection, info, width, height, settings, lighting, camera);
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const Options o(specs(), argc, argv, 1);
    if (o.has("help")) {
      std::printf("%s\n%s", kUsage, Options::help(specs()).c_str());
      return 0;
    }
    return run(o);
  } catch (const UsageError& e) {
    return options::fail("terralux-view", e.what(), 1);
  } catch (const std::exception& e) {
    return options::fail("terralux-view", e.what(), 1);
  }
}
