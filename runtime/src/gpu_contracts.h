// The C++ side of the GPU contract (shaders/gpu_contracts.glsl): the binding points and layout sizes every pass
// and shader share, and the std430 structs the renderer uploads, each checked against its GLSL layout here.
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/mat4x4.hpp>
#include <glm/vec4.hpp>

#include "gpu_contracts.glsl"

namespace vxp::gpu {

// shaders/instance_table.glsl FrameInstance (std430: a mat3 is three vec4 columns).
struct FrameInstance {
  glm::mat4 model_view;
  glm::vec4 normal_to_view[3];
  glm::vec4 view_to_object[3];
  glm::vec4 camera_object;  // w: the pre-pass occlusion margin
  glm::vec4 tint;
  glm::ivec4 rect;
  glm::vec4 smoothing;  // x: Eq. 1's distance unit, y: the smoothing's depth tolerance
  glm::uvec4 ids;       // x: object id, y: first appended-point bit (~0: none), z: trust front faces
};
static_assert(sizeof(FrameInstance) == FRAME_INSTANCE_BYTES);
static_assert(offsetof(FrameInstance, normal_to_view) == 64 && offsetof(FrameInstance, view_to_object) == 112);
static_assert(offsetof(FrameInstance, camera_object) == 160 && offsetof(FrameInstance, rect) == 192);
static_assert(offsetof(FrameInstance, smoothing) == 208 && offsetof(FrameInstance, ids) == 224);

// shaders/deferred_shading.frag FrameMaterial: one material of the frame's table (frame_materials.h).
struct FrameMaterial {
  glm::vec4 emissive_metallic;  // rgb: emissive, linear; a: metallic
  glm::vec4 roughness;          // x: perceptual roughness; yzw: 0
};
static_assert(sizeof(FrameMaterial) == FRAME_MATERIAL_BYTES);

// An indirect glDrawArrays command (ssbvb_filter.comp DrawCommand).
struct DrawCommand {
  std::uint32_t vertex_count, instance_count, first_vertex, base_instance;
};
static_assert(sizeof(DrawCommand) == DRAW_COMMAND_BYTES);

// shaders/march_stats.glsl MarchStats.
struct MarchStats {
  std::uint32_t filled, marched, steps_sum_lo, steps_sum_hi, steps_max, reserved[3];
};
static_assert(sizeof(MarchStats) == MARCH_STATS_BYTES);

}  // namespace vxp::gpu
