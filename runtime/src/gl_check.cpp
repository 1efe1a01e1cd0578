#include "vxp/runtime/gl_check.h"

#include <epoxy/gl.h>

#include <cstdio>
#include <string>

#include "vxp/formats/error.h"

namespace vxp {

namespace {
const char* gl_error_name(GLenum error) {
  switch (error) {
    case GL_INVALID_ENUM:
      return "GL_INVALID_ENUM";
    case GL_INVALID_VALUE:
      return "GL_INVALID_VALUE";
    case GL_INVALID_OPERATION:
      return "GL_INVALID_OPERATION";
    case GL_INVALID_FRAMEBUFFER_OPERATION:
      return "GL_INVALID_FRAMEBUFFER_OPERATION";
    case GL_OUT_OF_MEMORY:
      return "GL_OUT_OF_MEMORY";
    case GL_STACK_OVERFLOW:
      return "GL_STACK_OVERFLOW";
    case GL_STACK_UNDERFLOW:
      return "GL_STACK_UNDERFLOW";
    default:
      return "unknown GL error";
  }
}
}  // namespace

void check_gl(const char* call) {
  const GLenum error = glGetError();
  if (error == GL_NO_ERROR) return;
  // Drain the queue so the next check reports its own call.
  while (glGetError() != GL_NO_ERROR) {
  }
  throw Error(ErrorKind::environment, std::string("OpenGL: ") + call + " failed with " + gl_error_name(error));
}

}  // namespace vxp
