#version 450
// The proxy pre-pass (paper 4.2.2 step 2), drawn with both faces, no depth test, and MIN blending on target 0:
//   target 0 (RG32F): x the linear depth of the nearest front face, y minus that of the farthest back face, so the
//            filter marches only between where the pixel's ray first enters the proxy and where it last leaves it;
//   target 1 (R32UI): 1 + the instance's index in the frame's instance table, so the filter knows whose ray to
//            march (the instances of one layer have disjoint rectangles: one instance a pixel).
// Fragments outside the instance's screen rectangle are dropped, and a fragment that survives the occlusion test
// marks its instance as not hidden and its tile as one the filter must march (screen_tiles.glsl).
//
// Occlusion: instances are drawn nearest first, so the G-buffer already holds what lies in front. The proxy
// encloses the instance's voxels, so where a face lies behind the G-buffer's depth no voxel on that pixel's ray
// beyond it can be seen: a front face there is dropped (the nearest front face behind it means every voxel is
// hidden, and the filter starts no march), and so is a back face of an instance the eye is outside of. Back faces
// of an instance the eye may be inside (it starts its rays at the near plane) are kept: voxels between the eye and
// them may still be in front.
in vec3 v_view;
uniform bool occlusion_test;
#include "pixel_ray.glsl"
#include "instance_table.glsl"
#include "screen_tiles.glsl"
layout(binding = UNIT_GBUFFER_POSITION) uniform sampler2D gbuffer_position;  // w: linear depth, 0 where nothing
layout(location = 0) out vec2 span;
layout(location = 1) out uint instance_plus_one;
flat in int v_instance;
// 1 for each instance of which a fragment survived (cleared each frame; read for FrameStats::instances_occluded).
layout(std430, binding = BINDING_INSTANCE_SEEN) writeonly buffer InstanceSeen { uint instance_seen[]; };
void main() {
  ivec4 rect = frame_instances[v_instance].rect;
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  if (any(lessThan(pixel, rect.xy)) || any(greaterThanEqual(pixel, rect.zw))) discard;
  // How far the drawn level's cubes may reach out of this proxy (FramePlan::proxy_reach_cells).
  float occlusion_margin = frame_instances[v_instance].camera_object.w;
  bool trust_front = frame_instances[v_instance].ids.z != 0u;
  float depth = -v_view.z;
  if (occlusion_test && (gl_FrontFacing || trust_front)) {
    float drawn = texelFetch(gbuffer_position, pixel, 0).w;
    if (drawn > 0.0 && depth > drawn + occlusion_margin) discard;
  }
  instance_seen[v_instance] = 1u;
  proxy_tiles[screen_tile(pixel)] = layer_stamp;
  const float kNone = uintBitsToFloat(0x7F800000u);
  span = gl_FrontFacing ? vec2(depth, kNone) : vec2(kNone, -depth);
  instance_plus_one = uint(v_instance + 1);
}
