#version 450
// Billboards (paper 3.2, Listing 4): the G-buffer of the voxel's cube where this pixel sees it.
#include "pixel_ray.glsl"
#include "gbuffer_outputs.glsl"
#include "voxel_surface.glsl"
flat in uint g_point;
void main() {
  if (!write_voxel_fragment(g_point)) discard;
}
