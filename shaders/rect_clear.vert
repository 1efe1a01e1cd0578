#version 450
// Clears the proxy pre-pass targets over the screen rectangles of a layer of instances (one instanced draw
// instead of a scissored clear per instance): two triangles over instance (instance_base + gl_InstanceID)'s
// rectangle.
#include "pixel_ray.glsl"
#include "instance_table.glsl"
uniform int instance_base;
void main() {
  ivec4 rect = frame_instances[instance_base + gl_InstanceID].rect;
  const ivec2 corners[6] = ivec2[6](ivec2(0, 0), ivec2(1, 0), ivec2(0, 1), ivec2(1, 0), ivec2(1, 1), ivec2(0, 1));
  ivec2 c = corners[gl_VertexID];
  vec2 pixel = vec2(mix(rect.xy, rect.zw, bvec2(c)));
  gl_Position = vec4(pixel / vec2(viewport_size) * 2.0 - 1.0, 0.0, 1.0);
}
