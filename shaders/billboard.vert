#version 450
// Billboards (paper 3.2, Listing 2): one point per SSBVB slot (`from_ssbvb`, W x H points) or per point of
// the level (the `points` mode, paper Table 1). No vertex attributes: the id comes from the slot.
layout(std430, binding = 2) readonly buffer Ssbvb { uint slots[]; };
uniform bool from_ssbvb;
flat out uint v_point;
void main() { v_point = from_ssbvb ? slots[gl_VertexID] : uint(gl_VertexID); }
