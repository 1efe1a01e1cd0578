#version 450
// Target 0: the normalized object-space entry (where the filter starts marching), w = +-(1 + the instance's
// index in the frame's instance table), + for a front face, - for a back face (the eye is inside the proxy), so
// the filter knows whose ray to march; target 1: the view-space (camera-relative) position, w = the object's id
// (paper 4.2.2 step 2: "the second will be used to handle scenes with numerous objects"). Fragments outside the
// instance's screen rectangle are dropped, and a fragment that survives the occlusion test marks its instance as
// not hidden.
//
// Occlusion: instances are drawn nearest first, so the G-buffer already holds what lies in front. The proxy
// encloses the instance's voxels, so where its nearest front face lies behind the G-buffer's depth every voxel
// on that pixel's ray is hidden: the fragment is dropped and the filter starts no march there. Back faces
// (an eye inside the proxy, or the near plane cutting it) are never dropped: voxels between the eye and the
// back face may still be in front. The renderer culls back faces for instances the eye is far from.
in vec3 v_normalized;
in vec3 v_view;
uniform bool occlusion_test;
#include "pixel_ray.glsl"
#include "instance_table.glsl"
layout(binding = UNIT_GBUFFER_POSITION) uniform sampler2D gbuffer_position;  // w: linear depth, 0 where nothing
layout(location = 0) out vec4 entry;
layout(location = 1) out vec4 world;
flat in int v_instance;
// 1 for each instance of which a fragment survived (cleared each frame; read for FrameStats::instances_occluded).
layout(std430, binding = BINDING_INSTANCE_SEEN) writeonly buffer InstanceSeen { uint instance_seen[]; };
void main() {
  ivec4 rect = frame_instances[v_instance].rect;
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  if (any(lessThan(pixel, rect.xy)) || any(greaterThanEqual(pixel, rect.zw))) discard;
  // Two cells of the drawn level: a coarse level's cube may reach that far out of the proxy, which encloses the
  // finest level's voxels.
  float occlusion_margin = frame_instances[v_instance].camera_object.w;
  float object_id = float(frame_instances[v_instance].ids.x);
  if (occlusion_test && gl_FrontFacing) {
    float drawn = texelFetch(gbuffer_position, ivec2(gl_FragCoord.xy), 0).w;
    if (drawn > 0.0 && -v_view.z > drawn + occlusion_margin) discard;
  }
  instance_seen[v_instance] = 1u;
  entry = vec4(v_normalized, (gl_FrontFacing ? 1.0 : -1.0) * float(v_instance + 1));
  world = vec4(v_view, object_id);
}
