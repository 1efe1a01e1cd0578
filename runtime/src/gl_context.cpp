#include "vxp/runtime/gl_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "vxp/formats/error.h"

namespace vxp {

namespace {

struct Attempt {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string failure;
};

std::string egl_error_name(EGLint error) {
  switch (error) {
    case EGL_NOT_INITIALIZED:
      return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS:
      return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC:
      return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE:
      return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG:
      return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT:
      return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY:
      return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH:
      return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER:
      return "EGL_BAD_PARAMETER";
    default: {
      char buf[32];
      std::snprintf(buf, sizeof buf, "EGL error 0x%04x", error);
      return buf;
    }
  }
}

// Initializes `display` and creates a current 4.5 core context on it, without a surface.
Attempt make_context(EGLDisplay display, bool debug) {
  Attempt a;
  a.display = display;
  EGLint major = 0, minor = 0;
  if (display == EGL_NO_DISPLAY || !eglInitialize(display, &major, &minor)) {
    a.failure = "eglInitialize: " + egl_error_name(eglGetError());
    a.display = EGL_NO_DISPLAY;
    return a;
  }
  const char* extensions = eglQueryString(display, EGL_EXTENSIONS);
  if (!extensions || !std::strstr(extensions, "EGL_KHR_surfaceless_context")) {
    a.failure = "no EGL_KHR_surfaceless_context";
    return a;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    a.failure = "eglBindAPI(OpenGL): " + egl_error_name(eglGetError());
    return a;
  }
  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint count = 0;
  if (!eglChooseConfig(display, config_attribs, &config, 1, &count) || count == 0) {
    // Surfaceless contexts need no config where EGL_KHR_no_config_context is present.
    config = EGL_NO_CONFIG_KHR;
  }
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                    4,
                                    EGL_CONTEXT_MINOR_VERSION,
                                    5,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                    EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                    EGL_CONTEXT_OPENGL_DEBUG,
                                    debug ? EGL_TRUE : EGL_FALSE,
                                    EGL_NONE};
  a.context = eglCreateContext(display, config, EGL_NO_CONTEXT, context_attribs);
  if (a.context == EGL_NO_CONTEXT) {
    a.failure = "no OpenGL 4.5 core context: " + egl_error_name(eglGetError());
    return a;
  }
  if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, a.context)) {
    a.failure = "eglMakeCurrent: " + egl_error_name(eglGetError());
    eglDestroyContext(display, a.context);
    a.context = EGL_NO_CONTEXT;
  }
  return a;
}

void GLAPIENTRY print_debug_message(GLenum, GLenum type, GLuint, GLenum severity, GLsizei, const GLchar* message,
                                    const void*) {
  if (severity == GL_DEBUG_SEVERITY_NOTIFICATION) return;
  std::fprintf(stderr, "vxp: GL %s: %s\n", type == GL_DEBUG_TYPE_ERROR ? "error" : "note", message);
}

}  // namespace

GlContext::GlContext(bool debug) {
  std::vector<std::string> failures;
  Attempt chosen;

  // 1. The EGL device platform: a real GPU. Mesa's software device is left for the surfaceless path.
  if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_device_enumeration") &&
      epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_EXT_platform_device")) {
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (eglQueryDevicesEXT(16, devices, &count)) {
      for (EGLint i = 0; i < count && chosen.context == EGL_NO_CONTEXT; ++i) {
        const char* device_extensions = eglQueryDeviceStringEXT(devices[i], EGL_EXTENSIONS);
        if (device_extensions && std::strstr(device_extensions, "EGL_MESA_device_software")) continue;
        Attempt a = make_context(eglGetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr), debug);
        if (a.context != EGL_NO_CONTEXT) {
          chosen = a;
          info_.platform = "device";
        } else {
          failures.push_back("EGL device " + std::to_string(i) + ": " + a.failure);
          if (a.display != EGL_NO_DISPLAY) eglTerminate(a.display);
        }
      }
    }
  } else {
    failures.push_back("EGL device platform: not offered");
  }

  // 2. Mesa's surfaceless platform (llvmpipe on machines without a GPU).
  if (chosen.context == EGL_NO_CONTEXT) {
    if (epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless")) {
      Attempt a =
          make_context(eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr), debug);
      if (a.context != EGL_NO_CONTEXT) {
        chosen = a;
        info_.platform = "surfaceless";
      } else {
        failures.push_back("Mesa surfaceless: " + a.failure);
        if (a.display != EGL_NO_DISPLAY) eglTerminate(a.display);
      }
    } else {
      failures.push_back("Mesa surfaceless platform: not offered (is libegl-mesa0 installed?)");
    }
  }

  if (chosen.context == EGL_NO_CONTEXT) {
    std::string message = "no headless OpenGL 4.5 core context:";
    for (const auto& f : failures) message += "\n  " + f;
    throw Error(ErrorKind::environment, message);
  }
  display_ = chosen.display;
  context_ = chosen.context;

  info_.vendor = reinterpret_cast<const char*>(glGetString(GL_VENDOR));
  info_.renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  info_.version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  info_.sparse_texture = has_extension("GL_ARB_sparse_texture");
  info_.sparse_texture2 = has_extension("GL_EXT_sparse_texture2");
  if (debug && epoxy_gl_version() >= 43) {
    glEnable(GL_DEBUG_OUTPUT);
    glEnable(GL_DEBUG_OUTPUT_SYNCHRONOUS);
    glDebugMessageCallback(print_debug_message, nullptr);
  }
}

GlContext::~GlContext() {
  if (display_) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_) eglDestroyContext(display_, context_);
    eglTerminate(display_);
  }
}

bool GlContext::has_extension(const char* name) const { return epoxy_has_gl_extension(name); }

}  // namespace vxp
