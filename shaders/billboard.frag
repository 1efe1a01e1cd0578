#version 450
// Billboards (paper 3.2, Listing 4): the G-buffer of the voxel's surface where this pixel sees it.
#include "pixel_ray.glsl"
#include "gbuffer_outputs.glsl"
#include "instance_table.glsl"
#include "voxel_surface.glsl"
#include "ssbvb_slot.glsl"
// The point id and cell alone: passing the decoded point as flat varyings makes llvmpipe's geometry stage slower
// than decoding the record again per fragment (measured: 290 ms against 86 ms per 1280x720 frame).
flat in uint g_point;
flat in uint g_instance;  // whose placement the instance table holds
flat in uvec3 g_cell;
uniform int id_source;  // as in billboard.vert: 0 the level's points, 1 or 2 the SSBVB
void main() {
  // A pixel belongs to the voxel its own ray found first (its SSBVB slot). A neighbour's billboard reaching over it
  // would meet the same surface only at a tie, and ties would be won in draw order, which the filter's atomic
  // compaction does not fix: so the slot decides, and frames are the same every time.
  if (id_source != 0) {
    uvec2 owner = slots[int(gl_FragCoord.y) * viewport_size.x + int(gl_FragCoord.x)].xy;
    if (owner != uvec2(g_point, g_instance)) discard;
  }
  vec3 origin, direction;
  instance_pixel_ray(g_instance, gl_FragCoord.xy, origin, direction);
  if (!write_voxel_surface(fetch_point(g_point, g_cell), origin, direction, placement_of(g_instance))) discard;
}
