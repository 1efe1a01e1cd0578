#version 450
// Billboards (paper 3.2, Listing 2): one point per voxel found by the filter (the compacted list of the pixels that
// found each voxel first, drawn indirectly), per SSBVB slot (the paper's W x H points, the empty ones dropped by the
// geometry shader), or per point of the level (the `points` mode, paper Table 1). No vertex attributes: each point
// says which point of which instance of the frame's instance table it is, and its cell.
#include "ssbvb_slot.glsl"
#include "point_fetch.glsl"
layout(std430, binding = BINDING_FILLED_PIXELS) readonly buffer FilledPixels { uint filled_pixels[]; };
uniform int id_source;  // 0: the level's points, 1: every SSBVB slot, 2: the voxels found
uniform int instance_base;
flat out uint v_point;
flat out uint v_instance;
flat out uvec3 v_cell;
void main() {
  if (id_source == 0) {
    v_point = uint(gl_VertexID);
    v_instance = uint(instance_base + gl_InstanceID);
    v_cell = fetch_point_cell(v_point);
    return;
  }
  // gl_VertexID starts at the command's first vertex. An empty slot (the W x H draw) is dropped by the geometry
  // shader before its instance or cell is used.
  uvec4 slot = slots[id_source == 1 ? gl_VertexID : int(filled_pixels[gl_VertexID])];
  v_point = slot.x;
  v_instance = slot.y;
  v_cell = slot_cell(slot);
}
