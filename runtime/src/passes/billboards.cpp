#include "billboards.h"

#include <epoxy/gl.h>

#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/gpu_point_cloud.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

namespace {
// The program, bound with the G-buffer and the voxel stencil, dropping voxels facing away beyond `backface_cos`,
// its ids from `id_source` (billboard.vert).
const ShaderProgram& use_billboards(const FrameContext& frame, float backface_cos, int id_source) {
  const ShaderProgram& p = frame.programs.get({"billboard.vert", "billboard.geom", "billboard.frag"});
  const FrameTargets& t = frame.targets;
  bind_gbuffer_for_voxels(t);
  p.use();
  set_object_uniforms(p, frame.plan.view, t.width, t.height);
  set_uniform(p, "backface_cos", backface_cos);
  glUniform1i(p.uniform("count_billboards"), frame.settings.stats);
  glUniform1i(p.uniform("id_source"), id_source);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_BILLBOARD_STATS, t.billboard_stats);
  glBindVertexArray(t.empty_vertex_array);
  return p;
}

// The points of `instance`'s level bound for the billboards (with their cells in the points mode, which draws
// them without a lookup).
const GpuPointCloud& bind_points(const FrameContext& frame, const ShaderProgram& p, const PlannedInstance& instance) {
  const bool cells = frame.settings.mode == RenderMode::points;
  const GpuPointCloud& points = instance.instance->object->points(instance.level, cells);
  points.bind(p);
  return points;
}
}  // namespace

void draw_ssbvb_billboards(const FrameContext& frame, const PlannedLayer& layer) {
  const FramePlan& plan = frame.plan;
  const bool filled_only = frame.settings.draw_filled_slots_only;
  // A slot's voxel is visible by construction: dropping it as back-facing would open a hole (an eye inside an
  // object sees nothing but back faces).
  const ShaderProgram& p = use_billboards(frame, -2.0f, filled_only ? 2 : 1);
  frame.timer.begin("billboards");
  if (filled_only) {
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, frame.targets.draws);
    for (const PlannedGroup& g : layer.groups) {
      bind_points(frame, p, plan.instances[g.instances.begin]);
      glDrawArraysIndirect(GL_POINTS, reinterpret_cast<const void*>(std::uintptr_t(g.draw) * DRAW_COMMAND_BYTES));
    }
    glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
  } else {
    // An instance a layer with the W x H draw (frame_plan.h).
    bind_points(frame, p, plan.instances[layer.instances.begin]);
    glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(std::uint64_t(frame.targets.width) * frame.targets.height));
  }
  frame.timer.end();
  check_gl("billboard pass");
}

void draw_point_billboards(const FrameContext& frame, const PlannedLayer& layer) {
  // Among all points, most back-facing ones are hidden, and dropping them saves fragment work.
  const ShaderProgram& p = use_billboards(frame, frame.settings.backface_cos, 0);
  frame.timer.begin("billboards");
  for (const PlannedGroup& g : layer.groups) {
    const GpuPointCloud& points = bind_points(frame, p, frame.plan.instances[g.instances.begin]);
    glUniform1i(p.uniform("instance_base"), static_cast<GLint>(g.instances.begin));
    if (points.size() > 0)
      glDrawArraysInstanced(GL_POINTS, 0, static_cast<GLsizei>(points.size()),
                            static_cast<GLsizei>(g.instances.end - g.instances.begin));
  }
  frame.timer.end();
  check_gl("points pass");
}

}  // namespace vxp
