#include "billboards.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/trigonometric.hpp>

#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/gpu_point_cloud.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

namespace {

const std::vector<std::string>& stages_of(BillboardsVia via) {
  static const std::vector<std::string> gs{"billboard.vert", "billboard.geom", "billboard.frag"},
      sprites{"billboard_sprite.vert", "billboard.frag"}, pulled{"billboard_pulled.vert", "billboard.frag"},
      slots{"tile_quad.vert", "voxel_resolve.frag"};
  switch (via) {
    case BillboardsVia::sprites:
      return sprites;
    case BillboardsVia::pulled:
      return pulled;
    case BillboardsVia::slots:
      return slots;
    default:
      return gs;
  }
}

// Puts `p` in use with the uniforms every billboard program takes: dropping voxels facing away beyond
// `backface_cos`, its points from `id_source` (billboard_extent.glsl), this layer's tile marks.
void use_program(const FrameContext& frame, const ShaderProgram& p, float backface_cos, int id_source) {
  const FrameTargets& t = frame.targets;
  p.use();
  set_object_uniforms(p, frame.plan.view, t.width, t.height);
  set_uniform(p, "backface_cos", backface_cos);
  glUniform1i(p.uniform("count_billboards"), frame.settings.stats);
  glUniform1i(p.uniform("id_source"), id_source);
  glUniform1ui(p.uniform("layer_stamp"), t.stamp);
  glUniform2i(p.uniform("screen_size"), t.width, t.height);
}

// The program of `via` in use, bound with the G-buffer and the voxel stencil (use_program).
const ShaderProgram& use_billboards(const FrameContext& frame, BillboardsVia via, float backface_cos, int id_source) {
  const ShaderProgram& p = frame.programs.get(stages_of(via));
  const FrameTargets& t = frame.targets;
  bind_gbuffer_for_voxels(t);
  use_program(frame, p, backface_cos, id_source);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_BILLBOARD_STATS, t.billboard_stats);
  glBindVertexArray(t.empty_vertex_array);
  if (via == BillboardsVia::sprites) glEnable(GL_PROGRAM_POINT_SIZE);
  return p;
}

// The points of `instance`'s level bound for the billboards (with their cells in the points mode, which draws
// them without a lookup).
const GpuPointCloud& bind_points(const FrameContext& frame, const ShaderProgram& p, const PlannedInstance& instance) {
  const bool cells = frame.settings.mode == RenderMode::points;
  const GpuPointCloud& points = instance.instance->object->points(instance.level, cells);
  points.bind(p, frame.settings.surface_slab_cells);
  return points;
}

// Whether point sprites draw the billboards of `group` whole: each is at most the driver's largest point size, and
// no rectangle touches the viewport's edge (GL clips a point by its centre).
bool sprites_fit(const FrameContext& frame, const PlannedGroup& group) {
  const FrameTargets& t = frame.targets;
  const double pixels_per_tan = t.height / (2 * std::tan(glm::radians(double(frame.plan.camera_fov_y)) / 2));
  for (std::uint32_t k = group.instances.begin; k < group.instances.end; ++k) {
    const PlannedInstance& p = frame.plan.instances[k];
    if (p.rect.x == 0 || p.rect.y == 0 || p.rect.z == t.width || p.rect.w == t.height || p.distance <= 0) return false;
    // A cube's diagonal at the instance's nearest point, in pixels, and the billboard's margin.
    const double pixels = std::sqrt(3.0) * p.instance->cell_size_world(p.level) / p.distance * pixels_per_tan + 2;
    if (pixels >= t.max_point_size) return false;
  }
  return true;
}

}  // namespace

BillboardsVia billboards_via(const FrameContext& frame) {
  BillboardsVia via = frame.settings.billboards_via;
  if (via == BillboardsVia::automatic)
    // Measured on llvmpipe (docs/BENCHMARKS.md, "Billboards"): its geometry stage runs in software, and the slots
    // cost a fragment per covered pixel. Elsewhere the paper's geometry shader, until measured there.
    via = frame.targets.llvmpipe && frame.settings.mode == RenderMode::ssbvb ? BillboardsVia::slots
                                                                             : BillboardsVia::geometry_shader;
  // Only the SSBVB has slots.
  if (via == BillboardsVia::slots && frame.settings.mode != RenderMode::ssbvb) via = BillboardsVia::geometry_shader;
  return via;
}

std::vector<gpu::DrawCommand> filled_draw_commands(const FrameContext& frame) {
  // Pulled quads count the voxels found as instances of a strip of 4 vertices, placed by the vertex shader.
  const bool pulled = billboards_via(frame) == BillboardsVia::pulled;
  std::vector<gpu::DrawCommand> commands;
  for (const PlannedLayer& layer : frame.plan.layers)
    for (const PlannedGroup& group : layer.groups)
      commands.push_back(pulled ? gpu::DrawCommand{4, 0, 0, 0} : gpu::DrawCommand{0, 1, group.filled_base, 0});
  return commands;
}

void draw_ssbvb_billboards(const FrameContext& frame, const PlannedLayer& layer) {
  const FramePlan& plan = frame.plan;
  const FrameTargets& t = frame.targets;
  const BillboardsVia via = billboards_via(frame);
  const bool filled_only = frame.settings.draw_filled_slots_only;
  const int id_source = filled_only ? 2 : 1;
  // A slot's voxel is visible by construction: dropping it as back-facing would open a hole (an eye inside an
  // object sees nothing but back faces).
  const ShaderProgram& p = use_billboards(frame, via, -2.0f, id_source);
  const ShaderProgram* gs =
      via == BillboardsVia::sprites ? &frame.programs.get(stages_of(BillboardsVia::geometry_shader)) : nullptr;
  frame.timer.begin("billboards");
  glBindBuffer(GL_DRAW_INDIRECT_BUFFER, t.draws);
  for (const PlannedGroup& g : layer.groups) {
    const PlannedInstance& first = plan.instances[g.instances.begin];
    const void* command = reinterpret_cast<const void*>(std::uintptr_t(g.draw) * DRAW_COMMAND_BYTES);
    if (via == BillboardsVia::slots) {
      // A quad per tile of the group where its filter found voxels (tile_quad.vert).
      bind_points(frame, p, first);
      glUniform1i(p.uniform("tile_list"), 1);
      glUniform1i(p.uniform("tile_base"), static_cast<GLint>(g.tile_base));
      glUniform1i(p.uniform("marks"), 1);
      glUniform1i(p.uniform("group_begin"), static_cast<GLint>(g.instances.begin));
      glUniform1i(p.uniform("group_end"), static_cast<GLint>(g.instances.end));
      glDrawArraysInstanced(GL_TRIANGLES, 0, 6, static_cast<GLsizei>(g.tile_count));
      continue;
    }
    // Sprites where they fit, else the geometry shader (the same billboards).
    const ShaderProgram& q = gs && !sprites_fit(frame, g) ? *gs : p;
    if (&q != &p) use_program(frame, q, -2.0f, id_source);
    bind_points(frame, q, first);
    const GLenum primitive = via == BillboardsVia::pulled ? GL_TRIANGLE_STRIP : GL_POINTS;
    if (via == BillboardsVia::pulled) glUniform1i(q.uniform("first_point"), filled_only ? GLint(g.filled_base) : 0);
    if (filled_only)
      glDrawArraysIndirect(primitive, command);
    else if (via == BillboardsVia::pulled)  // an instance a layer with the W x H draw (frame_plan.h)
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(std::uint64_t(t.width) * t.height));
    else
      glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(std::uint64_t(t.width) * t.height));
    if (&q != &p) p.use();
  }
  glBindBuffer(GL_DRAW_INDIRECT_BUFFER, 0);
  glDisable(GL_PROGRAM_POINT_SIZE);
  frame.timer.end();
  check_gl("billboard pass");
}

void draw_point_billboards(const FrameContext& frame, const PlannedLayer& layer) {
  const BillboardsVia via = billboards_via(frame);
  // Among all points, most back-facing ones are hidden, and dropping them saves fragment work.
  const ShaderProgram& p = use_billboards(frame, via, frame.settings.backface_cos, 0);
  const ShaderProgram* gs =
      via == BillboardsVia::sprites ? &frame.programs.get(stages_of(BillboardsVia::geometry_shader)) : nullptr;
  frame.timer.begin("billboards");
  for (const PlannedGroup& g : layer.groups) {
    const ShaderProgram& q = gs && !sprites_fit(frame, g) ? *gs : p;
    if (&q != &p) use_program(frame, q, frame.settings.backface_cos, 0);
    const GpuPointCloud& points = bind_points(frame, q, frame.plan.instances[g.instances.begin]);
    glUniform1i(q.uniform("instance_base"), static_cast<GLint>(g.instances.begin));
    const auto copies = static_cast<GLsizei>(g.instances.end - g.instances.begin);
    if (points.size() > 0 && via == BillboardsVia::pulled) {
      glUniform1i(q.uniform("first_point"), 0);
      glUniform1i(q.uniform("point_count"), static_cast<GLint>(points.size()));
      glDrawArraysInstanced(GL_TRIANGLE_STRIP, 0, 4, static_cast<GLsizei>(points.size()) * copies);
    } else if (points.size() > 0) {
      glDrawArraysInstanced(GL_POINTS, 0, static_cast<GLsizei>(points.size()), copies);
    }
    if (&q != &p) p.use();
  }
  glDisable(GL_PROGRAM_POINT_SIZE);
  frame.timer.end();
  check_gl("points pass");
}

}  // namespace vxp
