#version 450
// Billboards (paper 3.2, Listing 2): one point per SSBVB slot (W x H points, the empty ones dropped by the
// geometry shader), per filled slot (the filter's compacted list, drawn indirectly), or per point of the
// level (the `points` mode, paper Table 1). No vertex attributes: the id comes from the buffer.
layout(std430, binding = 2) readonly buffer Ssbvb { uint slots[]; };
layout(std430, binding = 7) readonly buffer FilledSlots { uint filled_ids[]; };
uniform int id_source;  // 0: the level's points, 1: every SSBVB slot, 2: the filled slots
flat out uint v_point;
void main() {
  v_point = id_source == 1 ? slots[gl_VertexID] : id_source == 2 ? filled_ids[gl_VertexID] : uint(gl_VertexID);
}
