#version 450
// Billboards (paper 3.2, Listing 2): one point per filled slot (the filter's compacted list, drawn
// indirectly), per SSBVB slot (the paper's W x H points, the empty ones dropped by the geometry shader), or per
// point of the level (the `points` mode, paper Table 1). No vertex attributes: each point says which point of
// which instance of the frame's instance table it is: a filled-list entry is (instance, point); a slot has its
// instance beside it; in the points mode, instance = instance_base + gl_InstanceID.
#include "gpu_contracts.glsl"
layout(std430, binding = BINDING_SSBVB_SLOTS) readonly buffer Ssbvb { uint slots[]; };
layout(std430, binding = BINDING_SLOT_INSTANCES) readonly buffer SlotInstances { uint slot_instances[]; };
layout(std430, binding = BINDING_FILLED_PAIRS) readonly buffer FilledPairs { uvec2 filled_pairs[]; };
uniform int id_source;  // 0: the level's points, 1: every SSBVB slot, 2: the filled slots
uniform int instance_base;
flat out uint v_point;
flat out uint v_instance;
void main() {
  if (id_source == 0) {
    v_point = uint(gl_VertexID);
    v_instance = uint(instance_base + gl_InstanceID);
  } else if (id_source == 1) {
    v_point = slots[gl_VertexID];  // EMPTY_POINT: dropped by the geometry shader before its instance is read
    v_instance = slot_instances[gl_VertexID];
  } else {
    uvec2 entry = filled_pairs[gl_VertexID];  // gl_VertexID starts at the command's first vertex
    v_instance = entry.x;
    v_point = entry.y;
  }
}
