// The SSBVB (paper 4.1, 5.1.1): one slot per pixel, the voxel the pixel's ray meets first: its point id
// (EMPTY_POINT for none), the instance it belongs to (an entry of the frame's instance table) and its cell at the
// drawn level, from which the billboard passes place it. Filled by the filter (and by the ray tracer, for its
// resolve); read by the billboards.
#include "gpu_contracts.glsl"

// x: point, y: instance, z: cell x | cell y << 16, w: cell z.
layout(std430, binding = BINDING_SSBVB_SLOTS) buffer Ssbvb { uvec4 slots[]; };

uvec4 make_slot(uint point, uint instance, uvec3 cell) { return uvec4(point, instance, cell.x | (cell.y << 16), cell.z); }
uvec3 slot_cell(uvec4 slot) { return uvec3(slot.z & 0xFFFFu, slot.z >> 16, slot.w); }
