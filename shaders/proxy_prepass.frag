#version 450
// The proxy pre-pass (paper 4.2.2 step 2), drawn with both faces, no depth test, and MIN blending on target 0:
//   target 0 (RGBA32F): x the linear depth of the nearest front face, y minus that of the farthest back face, so
//            the filter marches only between where the pixel's ray first enters the proxy and where it last leaves
//            it; z the depth of the nearest back face: nearer than the nearest front face, the ray starts inside
//            the proxy (the near plane cuts it), and the march starts at the near plane;
//   target 1 (R32UI): 1 + the instance's index in the frame's instance table, so the filter knows whose ray to
//            march (the instances of one layer have disjoint rectangles: one instance a pixel).
// Fragments outside the instance's screen rectangle are dropped, and a fragment that survives the occlusion test
// marks its instance as not hidden and its tile as one the filter must march (screen_tiles.glsl).
//
// Occlusion: instances are drawn nearest first, so the G-buffer already holds what lies in front. The proxy
// encloses the instance's voxels, so where a face lies behind the G-buffer's depth no voxel on that pixel's ray
// beyond it can be seen: a front face there is dropped (the nearest front face behind it means every voxel is
// hidden, and the filter starts no march), and a back face of an instance the eye is outside of is moved to the
// G-buffer's depth (below). Back faces of an instance the eye may be inside (it starts its rays at the near plane)
// are kept: voxels between the eye and them may still be in front.
in vec3 v_view;
uniform bool occlusion_test;
#include "pixel_ray.glsl"
#include "instance_table.glsl"
#include "screen_tiles.glsl"
layout(binding = UNIT_GBUFFER_POSITION) uniform sampler2D gbuffer_position;  // w: linear depth, 0 where nothing
layout(location = 0) out vec4 span;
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
  bool eye_outside = frame_instances[v_instance].ids.z != 0u;
  float depth = -v_view.z;
  bool hidden = false;
  float drawn = 0.0;
  if (occlusion_test && (gl_FrontFacing || eye_outside)) {
    drawn = texelFetch(gbuffer_position, pixel, 0).w;
    hidden = drawn > 0.0 && depth > drawn + occlusion_margin;
  }
  // A hidden front face is dropped. A hidden back face is moved to just behind what is drawn instead: dropped, a
  // nearer back face of a concave proxy would end the ray's march before voxels that lie in front of what is drawn
  // (between that face and the next entry). Alone, it proves nothing visible: it marks neither the instance nor the
  // tile. (A pixel that keeps only such a face marches from the near plane to it, in a tile another pixel marked:
  // the eye may be inside a coarse level's proxy, which reaches further than the plan's kProxyReach assumes.)
  if (hidden && gl_FrontFacing) discard;
  if (hidden) {
    depth = drawn + occlusion_margin;
  } else {
    instance_seen[v_instance] = 1u;
    proxy_tiles[screen_tile(pixel)] = layer_stamp;
  }
  const float kNone = uintBitsToFloat(0x7F800000u);
  span = gl_FrontFacing ? vec4(depth, kNone, kNone, kNone) : vec4(kNone, -depth, depth, kNone);
  instance_plus_one = uint(v_instance + 1);
}
