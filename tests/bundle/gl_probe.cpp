// gl-probe: what the GPU bundle's gpu-check records of a machine's OpenGL before it runs anything there. Opens the
// runtime's own headless context (vxp::GlContext: the EGL device platform, else Mesa's surfaceless one) and prints
// one JSON object on stdout: the EGL platform and vendor, GL vendor, renderer and version, the extensions the
// renderer's choices depend on (sparse textures and their relatives, timer queries, KHR_debug), and the sparse
// texture page sizes of the formats the lookup table uses (GL_VIRTUAL_PAGE_SIZE_{X,Y,Z}_ARB for 3D R32UI, and of
// R8UI and RGBA8 for comparison with the paper's 16^3). Exit 0 with a context, 3 (and {"error": ...}) without.
#include <epoxy/egl.h>
#include <epoxy/gl.h>

#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>

#include "vxp/formats/error.h"
#include "vxp/runtime/gl_context.h"

namespace {

nlohmann::json page_sizes(GLenum target, GLenum format) {
  GLint count = 0;
  glGetInternalformativ(target, format, GL_NUM_VIRTUAL_PAGE_SIZES_ARB, 1, &count);
  nlohmann::json sizes = nlohmann::json::array();
  if (count <= 0) return sizes;
  std::vector<GLint> x(count), y(count), z(count);
  glGetInternalformativ(target, format, GL_VIRTUAL_PAGE_SIZE_X_ARB, count, x.data());
  glGetInternalformativ(target, format, GL_VIRTUAL_PAGE_SIZE_Y_ARB, count, y.data());
  glGetInternalformativ(target, format, GL_VIRTUAL_PAGE_SIZE_Z_ARB, count, z.data());
  for (GLint i = 0; i < count; ++i) sizes.push_back({x[i], y[i], z[i]});
  return sizes;
}

}  // namespace

int main() {
  try {
    const vxp::GlContext context;
    const auto& info = context.info();
    nlohmann::json out{{"platform", info.platform},
                       {"gl_vendor", info.vendor},
                       {"gl_renderer", info.renderer},
                       {"gl_version", info.version}};
    if (const char* v = eglQueryString(eglGetCurrentDisplay(), EGL_VENDOR)) out["egl_vendor"] = v;
    if (const char* v = eglQueryString(eglGetCurrentDisplay(), EGL_VERSION)) out["egl_version"] = v;
    nlohmann::json extensions = nlohmann::json::object();
    for (const char* name : {"GL_ARB_sparse_texture", "GL_ARB_sparse_texture2", "GL_EXT_sparse_texture2",
                             "GL_ARB_sparse_texture_clamp", "GL_ARB_sparse_buffer", "GL_ARB_timer_query",
                             "GL_KHR_debug", "GL_ARB_shader_draw_parameters", "GL_NV_gpu_shader5"})
      extensions[name] = context.has_extension(name);
    out["extensions"] = extensions;
    GLint extension_count = 0;
    glGetIntegerv(GL_NUM_EXTENSIONS, &extension_count);
    out["extension_count"] = extension_count;
    if (info.sparse_texture) {
      GLint max_3d = 0;
      glGetIntegerv(GL_MAX_SPARSE_3D_TEXTURE_SIZE_ARB, &max_3d);
      out["sparse"] = {{"max_3d_texture_size", max_3d},
                       {"page_sizes_3d_r32ui", page_sizes(GL_TEXTURE_3D, GL_R32UI)},
                       {"page_sizes_3d_r8ui", page_sizes(GL_TEXTURE_3D, GL_R8UI)},
                       {"page_sizes_3d_rgba8", page_sizes(GL_TEXTURE_3D, GL_RGBA8)}};
    }
    GLint max_3d_texture = 0;
    glGetIntegerv(GL_MAX_3D_TEXTURE_SIZE, &max_3d_texture);
    out["max_3d_texture_size"] = max_3d_texture;
    std::cout << out.dump(2) << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cout << nlohmann::json{{"error", e.what()}}.dump(2) << "\n";
    return static_cast<int>(vxp::ErrorKind::environment);
  }
}
