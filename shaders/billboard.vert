#version 450
// Billboards (paper 3.2, Listing 2): one point per SSBVB slot (W x H points, the empty ones dropped by the
// geometry shader), per filled slot (the filter's compacted list, drawn indirectly), or per point of the
// level (the `points` mode, paper Table 1). No vertex attributes: the id comes from the buffer.
// Batched (INSTANCE_BATCHES): each point also says which instance of the frame's instance table it belongs to:
// a filled-list entry is (instance, point); in the points mode, instance = instance_base + gl_InstanceID.
layout(std430, binding = 2) readonly buffer Ssbvb { uint slots[]; };
layout(std430, binding = 7) readonly buffer FilledSlots { uint filled_ids[]; };
uniform int id_source;  // 0: the level's points, 1: every SSBVB slot, 2: the filled slots
flat out uint v_point;
#ifdef INSTANCE_BATCHES
layout(std430, binding = 12) readonly buffer FilledPairs { uvec2 filled_pairs[]; };
uniform int instance_base;
flat out uint v_instance;
void main() {
  if (id_source == 0) {
    v_point = uint(gl_VertexID);
    v_instance = uint(instance_base + gl_InstanceID);
  } else {
    uvec2 entry = filled_pairs[gl_VertexID];  // gl_VertexID starts at the command's first vertex
    v_instance = entry.x;
    v_point = entry.y;
  }
}
#else
void main() {
  v_point = id_source == 1 ? slots[gl_VertexID] : id_source == 2 ? filled_ids[gl_VertexID] : uint(gl_VertexID);
}
#endif
