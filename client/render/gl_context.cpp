#include "gl_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <cstring>

namespace terralux::render {

std::vector<unsigned char> GlContext::readPixels() {
  bindFramebuffer();
  const int w = width(), h = height();
  std::vector<unsigned char> rgba(static_cast<std::size_t>(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  std::vector<unsigned char> rgb(static_cast<std::size_t>(w) * h * 3);
  for (int r = 0; r < h; ++r)  // GL's row 0 is the bottom
    for (int c = 0; c < w; ++c)
      std::memcpy(&rgb[(static_cast<std::size_t>(r) * w + c) * 3],
                  &rgba[(static_cast<std::size_t>(h - 1 - r) * w + c) * 4], 3);
  return rgb;
}

std::string GlContext::describe() {
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  return std::string(version ? version : "?") + " on " + (renderer ? renderer : "?");
}

namespace {

class HeadlessContext final : public GlContext {
 public:
  HeadlessContext(int width, int height, GlProfile profile) : width_(width), height_(height) {
    if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless"))
      throw GlError("EGL: the surfaceless platform (EGL_MESA_platform_surfaceless) is missing");
    display_ = eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY,
                                        nullptr);
    if (display_ == EGL_NO_DISPLAY || !eglInitialize(display_, nullptr, nullptr))
      throw GlError("EGL: cannot initialise the surfaceless display");
    if (!eglBindAPI(EGL_OPENGL_API)) throw GlError("EGL: no desktop OpenGL");
    // Any config will do (we draw into our own framebuffer); without one, a config-less
    // context (EGL_KHR_no_config_context).
    const EGLint configAttribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                    EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = EGL_NO_CONFIG_KHR;
    EGLint count = 0;
    if ((!eglChooseConfig(display_, configAttribs, &config, 1, &count) || count < 1) &&
        !epoxy_has_egl_extension(display_, "EGL_KHR_no_config_context"))
      throw GlError("EGL: no OpenGL config");
    if (count < 1) config = EGL_NO_CONFIG_KHR;
    const EGLint core[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                           EGL_CONTEXT_OPENGL_PROFILE_MASK,
                           EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    const EGLint compat[] = {EGL_CONTEXT_OPENGL_PROFILE_MASK,
                             EGL_CONTEXT_OPENGL_COMPATIBILITY_PROFILE_BIT, EGL_NONE};
    context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT,
                                profile == GlProfile::kCore33 ? core : compat);
    if (context_ == EGL_NO_CONTEXT) throw GlError("EGL: cannot create an OpenGL context");
    if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw GlError("EGL: cannot make the context current without a surface");
    glGenFramebuffers(1, &fbo_);
    glGenRenderbuffers(2, rbo_);
    glBindRenderbuffer(GL_RENDERBUFFER, rbo_[0]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
    glBindRenderbuffer(GL_RENDERBUFFER, rbo_[1]);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, width, height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rbo_[0]);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rbo_[1]);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw GlError("GL: the offscreen framebuffer is incomplete");
  }
  ~HeadlessContext() override {
    glDeleteFramebuffers(1, &fbo_);
    glDeleteRenderbuffers(2, rbo_);
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
  int width() const override { return width_; }
  int height() const override { return height_; }
  void bindFramebuffer() override {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, width_, height_);
  }
  void present() override { glFinish(); }

 private:
  int width_, height_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
  GLuint fbo_ = 0, rbo_[2] = {0, 0};
};

class WindowContext final : public GlContext {
 public:
  WindowContext(int width, int height, GlProfile profile, const std::string& title) {
    if (!glfwInit()) throw GlError("GLFW: cannot initialise (no display? try xvfb-run)");
    if (profile == GlProfile::kCore33) {
      glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 3);
      glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
      glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
      glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    }
    glfwWindowHint(GLFW_DEPTH_BITS, 24);
    window_ = glfwCreateWindow(width, height, title.c_str(), nullptr, nullptr);
    if (!window_) {
      glfwTerminate();
      throw GlError("GLFW: cannot open a window with the requested OpenGL");
    }
    glfwMakeContextCurrent(window_);
    glfwSwapInterval(1);
  }
  ~WindowContext() override {
    glfwDestroyWindow(window_);
    glfwTerminate();
  }
  int width() const override {
    int w, h;
    glfwGetFramebufferSize(window_, &w, &h);
    return w;
  }
  int height() const override {
    int w, h;
    glfwGetFramebufferSize(window_, &w, &h);
    return h;
  }
  void bindFramebuffer() override {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glViewport(0, 0, width(), height());
  }
  void present() override { glfwSwapBuffers(window_); }
  bool shouldClose() override {
    glfwPollEvents();
    return glfwWindowShouldClose(window_);
  }
  GLFWwindow* window() override { return window_; }

 private:
  GLFWwindow* window_ = nullptr;
};

}  // namespace

std::unique_ptr<GlContext> makeHeadlessContext(int width, int height, GlProfile profile) {
  return std::make_unique<HeadlessContext>(width, height, profile);
}

std::unique_ptr<GlContext> makeWindowContext(int width, int height, GlProfile profile,
                                             const std::string& title) {
  return std::make_unique<WindowContext>(width, height, profile, title);
}

}  // namespace terralux::render
