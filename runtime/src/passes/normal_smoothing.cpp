#include "normal_smoothing.h"

#include <epoxy/gl.h>

#include "vxp/runtime/gl_check.h"

namespace vxp {

void draw_normal_smoothing(const FrameContext& frame, const Camera& camera) {
  const RenderSettings& settings = frame.settings;
  const FrameTargets& t = frame.targets;
  const FramePlan& plan = frame.plan;
  const bool smooth = settings.smoothing && settings.smooth_max > 0 && !plan.instances.empty();
  const ShaderProgram* p = smooth ? &frame.programs.get({"fullscreen.vert", "smooth_normals.frag"}) : nullptr;
  frame.timer.begin("smooth");
  glCopyImageSubData(t.normal, GL_TEXTURE_2D, 0, 0, 0, 0, t.smoothed, GL_TEXTURE_2D, 0, 0, 0, 0, t.width, t.height, 1);
  if (p) {
    glBindFramebuffer(GL_FRAMEBUFFER, t.smooth_fbo);
    glDisable(GL_DEPTH_TEST);
    glStencilFunc(GL_EQUAL, kStencilVoxel, 0xFF);
    glStencilOp(GL_KEEP, GL_KEEP, GL_KEEP);
    p->use();
    // Eq. 1's distance unit and the depth tolerance of the nearest instance: the one that fills the most pixels.
    const PlannedInstance& nearest = plan.instances[plan.nearest];
    const glm::dmat4 projection = projection_matrix(camera, plan.depth, double(t.width) / t.height);
    set_uniform(*p, "inverse_projection", glm::mat4(glm::inverse(projection)));
    glUniform2i(p->uniform("viewport_size"), t.width, t.height);
    set_uniform(*p, "max_intensity", settings.smooth_max);
    set_uniform(*p, "min_distance", settings.smooth_min_distance);
    set_uniform(*p, "distance_unit", static_cast<float>(nearest.instance->source_bounds().radius));
    set_uniform(*p, "depth_tolerance", static_cast<float>(2 * nearest.instance->cell_size_world(nearest.level)));
    glBindTextureUnit(UNIT_GBUFFER_FIRST, t.normal);
    glBindTextureUnit(UNIT_GBUFFER_POSITION, t.position);
    glBindVertexArray(t.empty_vertex_array);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  frame.timer.end();
  check_gl("smoothing pass");
}

}  // namespace vxp
