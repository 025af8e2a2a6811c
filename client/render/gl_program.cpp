#include "gl_program.h"

#include <epoxy/gl.h>

#include <string>

#include "gl_context.h"

namespace terralux::render {

namespace {
unsigned compile(GLenum type, const char* source) {
  const unsigned s = glCreateShader(type);
  glShaderSource(s, 1, &source, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    glDeleteShader(s);
    throw GlError(std::string("GLSL: ") + log);
  }
  return s;
}
}  // namespace

unsigned linkProgram(const char* vertexSource, const char* fragmentSource) {
  const unsigned vs = compile(GL_VERTEX_SHADER, vertexSource);
  const unsigned fs = compile(GL_FRAGMENT_SHADER, fragmentSource);
  const unsigned program = glCreateProgram();
  glAttachShader(program, vs);
  glAttachShader(program, fs);
  glLinkProgram(program);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(program, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(program, sizeof log, nullptr, log);
    glDeleteProgram(program);
    throw GlError(std::string("GLSL: the program does not link: ") + log);
  }
  return program;
}

}  // namespace terralux::render
