#version 450
// Billboards (paper 3.2, Listing 3): drops empty slots and back-facing voxels, and emits the billboard quad
// (billboard_extent.glsl); the fragment shader trims it to the voxel.
#include "pixel_ray.glsl"
#include "instance_table.glsl"
#include "billboard_extent.glsl"

layout(points) in;
layout(triangle_strip, max_vertices = 4) out;

flat in uint v_point[];
flat in uint v_instance[];
flat in uvec3 v_cell[];
flat out uint g_point;
flat out uint g_instance;
flat out uvec3 g_cell;

void main() {
  Billboard b;
  if (!billboard_of(v_point[0], v_instance[0], v_cell[0], true, b)) return;
  for (int i = 0; i < 4; ++i) {
    g_point = v_point[0];
    g_instance = v_instance[0];
    g_cell = v_cell[0];
    gl_Position = vec4((i & 1) != 0 ? b.hi.x : b.lo.x, (i & 2) != 0 ? b.hi.y : b.lo.y, b.z, 1.0);
    EmitVertex();
  }
  EndPrimitive();
}
