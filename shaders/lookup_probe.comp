#version 450
// lookup() of lookup.glsl for a list of cells (GpuLookupTable::read_cells: tests and tools read the table through
// the very function the march uses).
#include "lookup.glsl"

layout(local_size_x = 64) in;
layout(std430, binding = BINDING_PROBE_CELLS) readonly buffer ProbeCells { uvec4 probe_cells[]; };
layout(std430, binding = BINDING_PROBE_IDS) writeonly buffer ProbeIds { uint probe_ids[]; };
uniform uint probe_count;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= probe_count) return;
  probe_ids[i] = lookup(ivec3(probe_cells[i].xyz));
}
