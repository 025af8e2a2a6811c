// GLSL programs: compile and link a vertex and a fragment shader, or throw GlError with the
// driver's log.
#pragma once

namespace terralux::render {

unsigned linkProgram(const char* vertexSource, const char* fragmentSource);

}  // namespace terralux::render
