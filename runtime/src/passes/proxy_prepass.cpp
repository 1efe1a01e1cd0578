#include "proxy_prepass.h"

#include <epoxy/gl.h>

#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

void draw_proxy_prepass(const FrameContext& frame, const PlannedLayer& layer) {
  const ShaderProgram& clear = frame.programs.get({"instance_rect.vert", "rect_clear.frag"});
  const ShaderProgram& pre = frame.programs.get({"proxy_prepass.vert", "proxy_prepass.frag"});
  const FrameTargets& t = frame.targets;
  frame.timer.begin("proxy");
  glBindFramebuffer(GL_FRAMEBUFFER, t.prepass_fbo);
  glDisable(GL_STENCIL_TEST);
  glDisable(GL_DEPTH_TEST);
  glBindVertexArray(t.empty_vertex_array);
  clear.use();
  set_object_uniforms(clear, frame.plan.view, t.width, t.height);
  glUniform1i(clear.uniform("instance_base"), static_cast<GLint>(layer.instances.begin));
  glDrawArraysInstanced(GL_TRIANGLES, 0, 6, static_cast<GLsizei>(layer.instances.end - layer.instances.begin));

  // Every face, no depth test: the span target keeps the nearest front face and the farthest back face by MIN
  // blending (proxy_prepass.frag); the instance target is an integer one, which blending leaves alone.
  glEnablei(GL_BLEND, 0);
  glBlendEquationi(0, GL_MIN);
  glBlendFunci(0, GL_ONE, GL_ONE);
  pre.use();
  set_object_uniforms(pre, frame.plan.view, t.width, t.height);
  glUniform1i(pre.uniform("occlusion_test"), frame.settings.occlusion_culling);
  glUniform1ui(pre.uniform("layer_stamp"), t.stamp);
  glBindTextureUnit(UNIT_GBUFFER_POSITION, t.position);
  for (const InstanceRange& draw : layer.prepass_draws) {
    const PlannedInstance& first = frame.plan.instances[draw.begin];
    glUniform1i(pre.uniform("instance_base"), static_cast<GLint>(draw.begin));
    glFrontFace(first.mirrored ? GL_CW : GL_CCW);
    first.instance->object->proxy(first.level, frame.settings.per_level_proxy)
        .draw_instances(static_cast<int>(draw.end - draw.begin), first.box_proxy);
  }
  glFrontFace(GL_CCW);
  glDisablei(GL_BLEND, 0);
  glEnable(GL_DEPTH_TEST);
  glEnable(GL_STENCIL_TEST);
  frame.timer.end();
  check_gl("proxy pre-pass");
}

}  // namespace vxp
