// Where terralux-view draws: a GLFW window, or a headless EGL context (Mesa's surfaceless
// platform; llvmpipe on machines without a GPU) rendering into an offscreen framebuffer.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

struct GLFWwindow;

namespace terralux::render {

class GlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Which OpenGL: 3.3 core for the shader path, or the compatibility profile, which keeps the
// fixed-function multitexture pipeline of the seed.
enum class GlProfile { kCore33, kCompatibility };

class GlContext {
 public:
  virtual ~GlContext() = default;
  virtual int width() const = 0;
  virtual int height() const = 0;
  // Binds the framebuffer to draw into (the window's, or the offscreen one).
  virtual void bindFramebuffer() = 0;
  // Ends a frame: swaps the window's buffers, or finishes the offscreen drawing.
  virtual void present() = 0;
  // Window: polls events and says whether the user asked to close it. Headless: false.
  virtual bool shouldClose() { return false; }
  virtual GLFWwindow* window() { return nullptr; }
  // The framebuffer as 8-bit RGB, row 0 at the top.
  std::vector<unsigned char> readPixels();
  // GL_VERSION and GL_RENDERER, for logs.
  static std::string describe();
};

// Headless: EGL surfaceless display, an offscreen framebuffer of width x height (RGBA8 colour
// with a 24-bit depth buffer). Throws GlError naming what EGL or GL refused.
std::unique_ptr<GlContext> makeHeadlessContext(int width, int height, GlProfile profile);

// A window through GLFW (needs a display; Xvfb works). Throws GlError.
std::unique_ptr<GlContext> makeWindowContext(int width, int height, GlProfile profile,
                                             const std::string& title);

}  // namespace terralux::render
