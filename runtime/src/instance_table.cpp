#include "instance_table.h"

#include <epoxy/gl.h>

#include <vector>

#include "gpu_contracts.h"

namespace vxp {

void upload_instance_table(const FramePlan& plan, const FrameTargets& targets, const FrameMaterials& materials) {
  std::vector<gpu::FrameInstance> table(plan.instances.size());
  for (std::size_t i = 0; i < table.size(); ++i) {
    const PlannedInstance& p = plan.instances[i];
    gpu::FrameInstance& e = table[i];
    e.model_view = p.m.model_view;
    for (int c = 0; c < 3; ++c) {
      e.normal_to_view[c] = glm::vec4(p.m.normal_to_view[c], 0.0f);
      e.view_to_object[c] = glm::vec4(p.m.view_to_object[c], 0.0f);
    }
    // w: the pre-pass occlusion margin, as far as the drawn level's cubes may reach out of the proxy drawn.
    e.camera_object =
        glm::vec4(p.m.camera_object, static_cast<float>(plan.proxy_reach_cells * p.instance->cell_size_world(p.level)));
    e.tint = glm::vec4(p.instance->tint, 1.0f);
    e.rect = p.rect;
    // Eq. 1 per instance: distances in units of its own bounding radius, taps within two of its cells in depth.
    e.smoothing = glm::vec4(static_cast<float>(p.instance->source_bounds().radius),
                            static_cast<float>(2 * p.instance->cell_size_world(p.level)), 0.0f, 0.0f);
    // z: whether the eye is outside the proxy, so that the pre-pass may drop its back faces behind what is drawn;
    // w: where its object's materials start in the frame's material table.
    e.ids = glm::uvec4(p.instance->id, p.appended_bit, p.back_faces ? 0u : 1u, materials.base_of(p.instance->object));
  }
  FrameTargets::fill(targets.instances, table.data(), table.size() * sizeof(gpu::FrameInstance));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_FRAME_INSTANCES, targets.instances);
}

}  // namespace vxp
