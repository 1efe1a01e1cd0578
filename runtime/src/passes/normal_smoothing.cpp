#include "normal_smoothing.h"

#include <epoxy/gl.h>

#include "vxp/runtime/gl_check.h"

namespace vxp {

void draw_normal_smoothing(const FrameContext& frame, const Camera& camera) {
  const RenderSettings& settings = frame.settings;
  const FrameTargets& t = frame.targets;
  const FramePlan& plan = frame.plan;
  const bool smooth = settings.smoothing && settings.smooth_max > 0 && !plan.instances.empty();
  const ShaderProgram& p = frame.programs.get({"tile_quad.vert", "smooth_normals.frag"});
  frame.timer.begin("smooth");
  glBindFramebuffer(GL_FRAMEBUFFER, t.smooth_fbo);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_STENCIL_TEST);
  p.use();
  const glm::dmat4 projection = projection_matrix(camera, plan.depth, double(t.width) / t.height);
  set_uniform(p, "inverse_projection", glm::mat4(glm::inverse(projection)));
  glUniform2i(p.uniform("viewport_size"), t.width, t.height);
  glUniform2i(p.uniform("screen_size"), t.width, t.height);
  glUniform1i(p.uniform("tiles_per_row"), t.tiles_x);
  glUniform1i(p.uniform("tile_list"), 0);
  glUniform1i(p.uniform("marks"), 0);
  // MaxI 0 keeps every normal (Eq. 1 gives no spacing).
  set_uniform(p, "max_intensity", smooth ? settings.smooth_max : 0.0f);
  set_uniform(p, "min_distance", settings.smooth_min_distance);
  glBindTextureUnit(UNIT_GBUFFER_FIRST, t.normal);
  glBindTextureUnit(UNIT_GBUFFER_POSITION, t.position);
  glBindTextureUnit(UNIT_GBUFFER_THIRD, t.smoothing);
  glBindTextureUnit(UNIT_GBUFFER_OBJECT, t.object);
  glBindVertexArray(t.empty_vertex_array);
  // A quad per tile the G-buffer got anything in (tile_quad.vert): the shading reads the smoothed normals there
  // only.
  glDrawArraysInstanced(GL_TRIANGLES, 0, 6, t.tiles_x * t.tiles_y);
  glEnable(GL_STENCIL_TEST);
  glEnable(GL_DEPTH_TEST);
  frame.timer.end();
  check_gl("smoothing pass");
}

}  // namespace vxp
