// A headless OpenGL 4.5 core context through EGL, with no window and no display server: the EGL device
// platform first (a GPU, e.g. NVIDIA's EGL), Mesa's surfaceless platform (llvmpipe) otherwise.
#pragma once

#include <string>

namespace vxp {

struct GlContextInfo {
  std::string platform;          // "device" or "surfaceless"
  std::string vendor;            // GL_VENDOR
  std::string renderer;          // GL_RENDERER
  std::string version;           // GL_VERSION
  bool sparse_texture = false;   // GL_ARB_sparse_texture
  bool sparse_texture2 = false;  // GL_EXT_sparse_texture2
};

class GlContext {
 public:
  // Creates the context and makes it current on this thread. Throws vxp::Error (environment) listing
  // what each platform answered when none gives an OpenGL 4.5 core context. `debug` turns on
  // KHR_debug output to stderr (on by default in debug builds).
  explicit GlContext(bool debug = kDebugBuild);
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  const GlContextInfo& info() const { return info_; }
  bool has_extension(const char* name) const;

#ifdef NDEBUG
  static constexpr bool kDebugBuild = false;
#else
  static constexpr bool kDebugBuild = true;
#endif

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  GlContextInfo info_;
};

}  // namespace vxp
