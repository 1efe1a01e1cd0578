#include "frame_materials.h"

#include <epoxy/gl.h>

#include "vxp/runtime/mesh_object.h"
#include "vxp/runtime/voxel_object.h"

namespace vxp {

std::uint32_t FrameMaterials::base_of(const void* object) const {
  const auto found = bases.find(object);
  return found == bases.end() ? NO_MATERIAL : found->second;
}

gpu::FrameMaterial frame_material(const MaterialParameters& m) {
  return {glm::vec4(m.emissive[0], m.emissive[1], m.emissive[2], m.metallic), glm::vec4(m.roughness, 0, 0, 0)};
}

FrameMaterials plan_frame_materials(const Scene& scene) {
  FrameMaterials out;
  auto add = [&](const void* object, std::span<const MaterialParameters> materials) {
    if (materials.empty() || out.bases.count(object)) return;
    out.bases[object] = static_cast<std::uint32_t>(out.table.size());
    for (const MaterialParameters& m : materials) out.table.push_back(frame_material(m));
  };
  for (const VoxelInstance& v : scene.voxels)
    if (v.object) add(v.object, v.object->materials());
  for (const MeshObject* mesh : scene.meshes) add(mesh, mesh->materials());
  return out;
}

void upload_frame_materials(const FrameMaterials& materials, const FrameTargets& targets) {
  FrameTargets::fill(targets.materials, materials.table.data(), materials.table.size() * sizeof(gpu::FrameMaterial));
  glBindBufferBase(GL_SHADER_STORAGE_BUFFER, BINDING_FRAME_MATERIALS, targets.materials);
}

}  // namespace vxp
