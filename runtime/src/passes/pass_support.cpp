#include "pass_support.h"

#include <epoxy/gl.h>

#include <cmath>

#include <glm/gtc/type_ptr.hpp>

namespace vxp {

void set_uniform(const ShaderProgram& p, const char* name, const glm::mat4& m) {
  glUniformMatrix4fv(p.uniform(name), 1, GL_FALSE, glm::value_ptr(m));
}
void set_uniform(const ShaderProgram& p, const char* name, const glm::mat3& m) {
  glUniformMatrix3fv(p.uniform(name), 1, GL_FALSE, glm::value_ptr(m));
}
void set_uniform(const ShaderProgram& p, const char* name, const glm::vec3& v) {
  glUniform3fv(p.uniform(name), 1, glm::value_ptr(v));
}
void set_uniform(const ShaderProgram& p, const char* name, float v) { glUniform1f(p.uniform(name), v); }

void set_object_uniforms(const ShaderProgram& p, const ObjectMatrices& m, int width, int height) {
  set_uniform(p, "model_view", m.model_view);
  set_uniform(p, "projection", m.projection);
  set_uniform(p, "normal_to_view", m.normal_to_view);
  set_uniform(p, "view_to_normalized", m.view_to_object);
  glUniform2f(p.uniform("frustum_tan"), m.frustum_tan.x, m.frustum_tan.y);
  set_uniform(p, "far_plane", m.far_plane);
  set_uniform(p, "camera_normalized", m.camera_object);
  set_uniform(p, "ray_t_near", m.ray_t_near);
  glUniform2i(p.uniform("viewport_size"), width, height);
}

void dispatch_over(const ShaderProgram& p, const glm::ivec4& rect) {
  glUniform4i(p.uniform("pixel_rect"), rect.x, rect.y, rect.z, rect.w);
  const int w = rect.z - rect.x, h = rect.w - rect.y;
  if (w > 0 && h > 0) glDispatchCompute((w + 7) / 8, (h + 7) / 8, 1);
}

void bind_gbuffer_for_voxels(const FrameTargets& targets) {
  glBindFramebuffer(GL_FRAMEBUFFER, targets.gbuffer_fbo);
  glEnable(GL_DEPTH_TEST);
  glStencilFunc(GL_ALWAYS, kStencilVoxel, 0xFF);
  glStencilOp(GL_KEEP, GL_KEEP, GL_REPLACE);
}

}  // namespace vxp
