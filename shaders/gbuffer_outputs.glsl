// The G-buffer every geometry pass writes (paper 3.3, Listing 4), so that all modes are shaded alike:
//   0 albedo   RGBA16F  linear base colour, a = 1 where something was drawn
//   1 position RGBA32F  view-space position (camera at the origin), w = linear depth (-z)
//   2 normal   RGBA16F  view-space unit normal, w = what drew it: 1 voxel, 0.5 triangle, 0 nothing
//   3 object   R32UI    the object id of the instance or mesh (0xFFFFFFFF nothing): picking, per-object shading
//   4 smoothing RG32F   voxels: Eq. 1's distance unit and depth tolerance of their instance (0 elsewhere)
//   5 material R32UI    the slot in the frame's material table (runtime/src/frame_materials.h): the object's
//                       material base plus the point's (or triangle's) material; NO_MATERIAL: the plain model
// The stencil says the same as normal.w (2 voxel, 1 triangle) for the passes that test it (paper 5.3).
#include "gpu_contracts.glsl"
layout(location = 0) out vec4 gbuffer_albedo;
layout(location = 1) out vec4 gbuffer_position;
layout(location = 2) out vec4 gbuffer_normal;
layout(location = 3) out uint gbuffer_object;
layout(location = 4) out vec2 gbuffer_smoothing;
layout(location = 5) out uint gbuffer_material;
uniform uint object_id;

// The G-buffer's material slot of material `id` of an object whose table starts at `base`.
uint gbuffer_material_slot(uint base, uint id) { return base == NO_MATERIAL ? NO_MATERIAL : base + id; }

const float GBUFFER_VOXEL = 1.0;
const float GBUFFER_TRIANGLE = 0.5;

vec3 srgb_to_linear(vec3 c) {
  return mix(c / 12.92, pow((c + 0.055) / 1.055, vec3(2.4)), greaterThan(c, vec3(0.04045)));
}
