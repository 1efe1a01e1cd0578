#include "ssbvb_filter.h"

#include <epoxy/gl.h>

#include <algorithm>
#include <vector>

#include "billboards.h"
#include "vxp/runtime/gl_check.h"
#include "vxp/runtime/gpu_point_cloud.h"
#include "vxp/runtime/gpu_lookup_table.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

void upload_filter_work(const FrameContext& frame) {
  const FramePlan& plan = frame.plan;
  const FrameTargets& t = frame.targets;
  const std::vector<gpu::DrawCommand> commands = filled_draw_commands(frame);
  FrameTargets::fill(t.tiles, plan.tiles.data(), plan.tiles.size() * sizeof(glm::uvec2));
  FrameTargets::fill(t.draws, commands.data(), commands.size() * sizeof(gpu::DrawCommand));
  const std::vector<std::uint32_t> unseen(plan.instances.size(), 0);
  FrameTargets::fill(t.instance_seen, unseen.data(), unseen.size() * 4);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_SSBVB_SLOTS, t.ssbvb);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_MARCH_STATS, t.march_stats);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_FILTER_TILES, t.tiles);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_FILLED_DRAWS, t.draws);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_FILLED_PIXELS, t.filled_pixels);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_INSTANCE_SEEN, t.instance_seen);
}

void run_ssbvb_filter(const FrameContext& frame, const PlannedLayer& layer) {
  const FramePlan& plan = frame.plan;
  FrameTargets& t = frame.targets;
  if (layer.appended_bits > 0) t.appended.clear(layer.appended_bits);
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_APPENDED_BITS, t.appended.buffer);
  // The tables (uploaded on first use) and programs first: neither is the filter's time.
  // The points too: an occupied cell is a hit only where the ray meets its surface (surface_slab.glsl).
  std::vector<const GpuLookupTable*> tables;
  std::vector<const GpuPointCloud*> points;
  for (const PlannedGroup& g : layer.groups) {
    const PlannedInstance& first = plan.instances[g.instances.begin];
    tables.push_back(&first.instance->object->lookup(first.level, frame.settings.lookup));
    points.push_back(&first.instance->object->points(first.level));
    frame.programs.get({"ssbvb_filter.comp"}, tables.back()->shader_defines());
  }
  frame.timer.begin("filter");
  for (std::size_t i = 0; i < layer.groups.size(); ++i) {
    const PlannedGroup& g = layer.groups[i];
    const GpuLookupTable& lookup = *tables[i];
    if (g.first_of_table) frame.stats.pages_resident += lookup.pages_resident();
    frame.stats.filter_pixels += std::uint64_t(g.tile_count) * FILTER_TILE_PIXELS * FILTER_TILE_PIXELS;
    const ShaderProgram& filter = frame.programs.get({"ssbvb_filter.comp"}, lookup.shader_defines());
    filter.use();
    set_object_uniforms(filter, plan.view, t.width, t.height);
    lookup.bind(filter);
    points[i]->bind(filter, frame.settings.surface_slab_cells);
    glUniform1i(filter.uniform("count_steps"), frame.settings.stats);
    glUniform1ui(filter.uniform("layer_stamp"), t.stamp);
    glUniform1i(filter.uniform("append_filled"), frame.settings.draw_filled_slots_only);
    glUniform1i(filter.uniform("count_instances"), billboards_via(frame) == BillboardsVia::pulled);
    glUniform1ui(filter.uniform("filled_base"), g.filled_base);
    glUniform1i(filter.uniform("tile_base"), static_cast<GLint>(g.tile_base));
    glUniform1i(filter.uniform("tile_count"), static_cast<GLint>(g.tile_count));
    glUniform1i(filter.uniform("group_begin"), static_cast<GLint>(g.instances.begin));
    glUniform1i(filter.uniform("group_end"), static_cast<GLint>(g.instances.end));
    glUniform1i(filter.uniform("group_draw"), static_cast<GLint>(g.draw));
    glBindImageTexture(IMAGE_PROXY_SPAN, t.proxy_span, 0, GL_FALSE, 0, GL_READ_ONLY, GL_RGBA32F);
    glBindImageTexture(IMAGE_PROXY_INSTANCE, t.proxy_instance, 0, GL_FALSE, 0, GL_READ_ONLY, GL_R32UI);
    if (g.tile_count > 0)
      glDispatchCompute(std::min<std::uint32_t>(g.tile_count, FILTER_TILES_PER_ROW),
                        (g.tile_count + FILTER_TILES_PER_ROW - 1) / FILTER_TILES_PER_ROW, 1);
  }
  glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_COMMAND_BARRIER_BIT);
  frame.timer.end();
  check_gl("SSBVB filter");
}

}  // namespace vxp
