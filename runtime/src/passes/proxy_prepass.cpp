#include "proxy_prepass.h"

#include <epoxy/gl.h>

#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

namespace {
// The pre-pass depth target's clear value inside a layer's rectangles (reversed Z: 0 is infinitely far).
constexpr float kPrepassClearDepth = 0.0f;
}  // namespace

void draw_proxy_prepass(const FrameContext& frame, const PlannedLayer& layer) {
  const ShaderProgram& clear = frame.programs.get({"rect_clear.vert", "rect_clear.frag"});
  const ShaderProgram& pre = frame.programs.get({"proxy_prepass.vert", "proxy_prepass.frag"});
  const FrameTargets& t = frame.targets;
  frame.timer.begin("proxy");
  glBindFramebuffer(GL_FRAMEBUFFER, t.prepass_fbo);
  glDisable(GL_STENCIL_TEST);
  clear.use();
  set_object_uniforms(clear, frame.plan.view, t.width, t.height);
  glUniform1i(clear.uniform("instance_base"), static_cast<GLint>(layer.instances.begin));
  set_uniform(clear, "clear_depth", kPrepassClearDepth);
  GLint depth_func = GL_LESS;
  glGetIntegerv(GL_DEPTH_FUNC, &depth_func);
  glDepthFunc(GL_ALWAYS);
  glBindVertexArray(t.empty_vertex_array);
  glDrawArraysInstanced(GL_TRIANGLES, 0, 6, static_cast<GLsizei>(layer.instances.end - layer.instances.begin));
  glDepthFunc(static_cast<GLenum>(depth_func));

  pre.use();
  set_object_uniforms(pre, frame.plan.view, t.width, t.height);
  glUniform1i(pre.uniform("occlusion_test"), frame.settings.occlusion_culling);
  glBindTextureUnit(UNIT_GBUFFER_POSITION, t.position);
  for (const InstanceRange& draw : layer.prepass_draws) {
    const PlannedInstance& first = frame.plan.instances[draw.begin];
    glUniform1i(pre.uniform("instance_base"), static_cast<GLint>(draw.begin));
    glFrontFace(first.mirrored ? GL_CW : GL_CCW);
    if (!first.back_faces) {
      glEnable(GL_CULL_FACE);
      glCullFace(GL_BACK);
    }
    first.instance->object->proxy().draw_instances(static_cast<int>(draw.end - draw.begin), first.box_proxy);
    glDisable(GL_CULL_FACE);
    glFrontFace(GL_CCW);
  }
  glEnable(GL_STENCIL_TEST);
  frame.timer.end();
  check_gl("proxy pre-pass");
}

}  // namespace vxp
