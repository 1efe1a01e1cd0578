// The frame's material table (shaders/deferred_shading.frag FrameMaterial): the materials of every voxel object
// and triangle object in the scene, each object's own table from a base slot on, so that the G-buffer's material
// slot (the object's base plus the point's or triangle's material index, gbuffer_outputs.glsl) names one entry
// whichever object drew the pixel. The same material gives the same entry in every mode: a package and the mesh it
// was converted from are shaded alike. An object without materials has base NO_MATERIAL and is shaded with the
// plain model (RenderSettings::blinn_phong). CPU-only planning, then one upload.
#pragma once

#include <cstdint>
#include <map>
#include <span>
#include <vector>

#include "frame_targets.h"
#include "gpu_contracts.h"
#include "vxp/formats/materials.h"
#include "vxp/runtime/renderer.h"

namespace vxp {

struct FrameMaterials {
  std::vector<gpu::FrameMaterial> table;
  std::map<const void*, std::uint32_t> bases;  // by VoxelObject or MeshObject; absent: NO_MATERIAL
  std::uint32_t base_of(const void* object) const;
};

// One entry per material, as the shading pass reads it.
gpu::FrameMaterial frame_material(const MaterialParameters& m);
// Each object with materials once (instances of one package share its entries), in scene order.
FrameMaterials plan_frame_materials(const Scene& scene);
// Fills targets.materials and binds it at BINDING_FRAME_MATERIALS.
void upload_frame_materials(const FrameMaterials& materials, const FrameTargets& targets);

}  // namespace vxp
