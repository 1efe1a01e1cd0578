#version 450
// The `raytrace` mode's G-buffer: the ray tracer found each pixel's voxel (slot = point id); this writes it
// with the same cube surface as a billboard would, so the modes differ only in how they find the voxel.
#include "pixel_ray.glsl"
#include "gbuffer_outputs.glsl"
#include "voxel_surface.glsl"
layout(std430, binding = 2) readonly buffer Ssbvb { uint slots[]; };
void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  uint id = slots[pixel.y * viewport_size.x + pixel.x];
  if (id == 0xFFFFFFFFu || !write_voxel_fragment(fetch_point(id))) discard;
}
