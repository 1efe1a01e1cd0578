#include "svo_raytrace.h"

#include <epoxy/gl.h>

#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/gpu_point_cloud.h"
#include "vxp/runtime/gpu_svo.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

void run_svo_raytrace(const FrameContext& frame, std::uint32_t index) {
  const ShaderProgram& p = frame.programs.get({"raytrace.comp"});
  const FrameTargets& t = frame.targets;
  const PlannedInstance& instance = frame.plan.instances[index];
  const GpuSvo& svo = instance.instance->object->svo(instance.level);
  // The points too: an occupied leaf is a hit only where the ray meets its surface (surface_slab.glsl).
  const GpuPointCloud& points = instance.instance->object->points(instance.level);
  const glm::ivec4& rect = instance.rect;
  frame.stats.filter_pixels += std::uint64_t(rect.z - rect.x) * (rect.w - rect.y);
  frame.timer.begin("raytrace");
  p.use();
  // The instance's own ray uniforms (pixel_ray.glsl): the traversal marches its rays directly.
  set_object_uniforms(p, instance.m, t.width, t.height);
  glUniform1i(p.uniform("count_steps"), frame.settings.stats);
  glUniform1ui(p.uniform("slot_instance"), index);
  svo.bind(p);
  points.bind(p, frame.settings.surface_slab_cells);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SSBVB_SLOTS, t.ssbvb);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_MARCH_STATS, t.march_stats);
  dispatch_over(p, rect);
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT);
  frame.timer.end();
  check_gl("SVO ray tracer");
}

void draw_voxel_resolve(const FrameContext& frame, std::uint32_t index) {
  const ShaderProgram& p = frame.programs.get({"instance_rect.vert", "voxel_resolve.frag"});
  const FrameTargets& t = frame.targets;
  const PlannedInstance& instance = frame.plan.instances[index];
  const GpuPointCloud& points = instance.instance->object->points(instance.level);
  bind_gbuffer_for_voxels(t);
  glBindVertexArray(t.empty_vertex_array);
  frame.timer.begin("resolve");
  p.use();
  points.bind(p, frame.settings.surface_slab_cells);
  set_object_uniforms(p, frame.plan.view, t.width, t.height);
  // Only the rectangle: the slots outside it may hold an earlier instance's voxels.
  glUniform1i(p.uniform("instance_base"), static_cast<GLint>(index));
  glUniform1i(p.uniform("group_begin"), static_cast<GLint>(index));
  glUniform1i(p.uniform("group_end"), static_cast<GLint>(index + 1));
  glDrawArrays(GL_TRIANGLES, 0, 6);
  frame.timer.end();
  check_gl("resolve pass");
}

}  // namespace vxp
