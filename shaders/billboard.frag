#version 450
// Billboards (paper 3.2, Listing 4): the G-buffer of the voxel's cube where this pixel sees it.
#include "pixel_ray.glsl"
#include "gbuffer_outputs.glsl"
#include "instance_table.glsl"
#include "voxel_surface.glsl"
// The point id alone: passing the decoded point as flat varyings makes llvmpipe's geometry stage slower
// than decoding the record again per fragment (measured: 290 ms against 86 ms per 1280x720 frame).
flat in uint g_point;
flat in uint g_instance;  // whose placement the instance table holds
layout(std430, binding = BINDING_SSBVB_SLOTS) readonly buffer Ssbvb { uint slots[]; };
layout(std430, binding = BINDING_SLOT_INSTANCES) readonly buffer SlotInstances { uint slot_instances[]; };
uniform int id_source;  // as in billboard.vert: 0 the level's points, 1 or 2 the SSBVB
void main() {
  // A pixel belongs to the voxel its own ray found first (its SSBVB slot and the slot's instance). A neighbour's
  // billboard reaching over it would meet the same cube surface only at a tie, and ties would be won in draw
  // order, which the filter's atomic compaction does not fix: so the slot decides, and frames are the same
  // every time.
  int slot = int(gl_FragCoord.y) * viewport_size.x + int(gl_FragCoord.x);
  if (id_source != 0 && slots[slot] != g_point) discard;
  if (id_source != 0 && slot_instances[slot] != g_instance) discard;
  vec3 origin, direction;
  instance_pixel_ray(g_instance, gl_FragCoord.xy, origin, direction);
  if (!write_voxel_surface(fetch_point(g_point), origin, direction, placement_of(g_instance))) discard;
}
