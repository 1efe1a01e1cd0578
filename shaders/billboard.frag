#version 450
// Billboards (paper 3.2, Listing 4): the G-buffer of the voxel's cube where this pixel sees it.
#include "pixel_ray.glsl"
#include "gbuffer_outputs.glsl"
#include "voxel_surface.glsl"
// The point id alone: passing the decoded point as flat varyings makes llvmpipe's geometry stage slower
// than decoding the record again per fragment (measured: 290 ms against 86 ms per 1280x720 frame).
flat in uint g_point;
layout(std430, binding = 2) readonly buffer Ssbvb { uint slots[]; };
uniform int id_source;  // as in billboard.vert: 0 the level's points, 1 or 2 the SSBVB
void main() {
  // A pixel belongs to the voxel its own ray found first (its SSBVB slot). A neighbour's billboard reaching
  // over it would meet the same cube surface only at a tie, and ties would be won in draw order, which the
  // filter's atomic compaction does not fix: so the slot decides, and frames are the same every time.
  if (id_source != 0 && slots[int(gl_FragCoord.y) * viewport_size.x + int(gl_FragCoord.x)] != g_point) discard;
  if (!write_voxel_fragment(fetch_point(g_point))) discard;
}
