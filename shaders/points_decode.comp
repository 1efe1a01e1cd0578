#version 450
// Decodes every point of a level into float attributes with the decoder the render passes use (point_fetch.glsl),
// so tests and tools can check that decoder against the C++ one (GpuPointCloud::download_decoded).
#include "point_fetch.glsl"

layout(local_size_x = 64) in;

struct DecodedPoint {
  vec4 position;  // xyz normalized object space, w = material
  vec4 normal;    // xyz unit normal, w = surface plane offset in cells
  vec4 srgba;
  vec4 reserved;
};
layout(std430, binding = BINDING_POINTS_DECODE_OUTPUT) writeonly buffer Decoded { DecodedPoint decoded[]; };

uniform uint point_count;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= point_count) return;
  VoxelPoint p = fetch_point(i, fetch_point_cell(i));
  decoded[i].position = vec4(p.centre, float(p.material));
  decoded[i].normal = vec4(p.normal, p.offset / cell_size);
  decoded[i].srgba = vec4(p.srgb, 1.0);
  decoded[i].reserved = vec4(0.0);
}
