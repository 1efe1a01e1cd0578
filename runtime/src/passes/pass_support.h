// What every pass of a frame is given, and the small GL helpers the passes share.
#pragma once

#include <cstdint>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

#include "frame_materials.h"
#include "frame_plan.h"
#include "frame_targets.h"
#include "gpu_contracts.h"
#include "pass_timer.h"
#include "program_cache.h"
#include "vxp/runtime/renderer.h"

namespace vxp {

// One frame: its settings, its plan, the targets it draws into, the programs, its timer, its counters and its
// material table.
struct FrameContext {
  const RenderSettings& settings;
  const FramePlan& plan;
  FrameTargets& targets;
  ProgramCache& programs;
  PassTimer& timer;
  FrameStats& stats;
  const FrameMaterials& materials;
};

// Stencil values of the G-buffer (paper 5.3): what drew a pixel, so smoothing touches voxels only.
constexpr std::uint32_t kStencilTriangle = 1;
constexpr std::uint32_t kStencilVoxel = 2;

void set_uniform(const ShaderProgram& p, const char* name, const glm::mat4& m);
void set_uniform(const ShaderProgram& p, const char* name, const glm::mat3& m);
void set_uniform(const ShaderProgram& p, const char* name, const glm::vec3& v);
void set_uniform(const ShaderProgram& p, const char* name, float v);

// The uniforms of pixel_ray.glsl, of an object's transforms (model_view, projection, normal_to_view) and of
// screen_tiles.glsl's tile rows, for a program in use. With the plan's `view` matrices they give view-space rays that
// instance_table.glsl maps per instance.
void set_object_uniforms(const ShaderProgram& p, const ObjectMatrices& m, int width, int height);

// Dispatches a pixel pass of 8x8 groups over `rect` (rect_pixel in pixel_ray.glsl).
void dispatch_over(const ShaderProgram& p, const glm::ivec4& rect);

// Binds the G-buffer for voxel geometry: depth test on, the voxel stencil written.
void bind_gbuffer_for_voxels(const FrameTargets& targets);

}  // namespace vxp
