#version 450
// Expands packed lod_points records into float attributes (cell centre in normalized object space
// [-1,1]^3, normal, uv, colour) with the decoder the render passes use (point_record.glsl), so tests and
// tools can check that decoder against the C++ one on every record.
#include "gpu_contracts.glsl"
#include "point_record.glsl"

layout(local_size_x = 64) in;

layout(std430, binding = BINDING_POINTS_DECODE_RECORDS) readonly buffer Records { uint words[]; };
struct DecodedPoint {
  vec4 position;  // xyz normalized object space, w = material
  vec4 normal;    // xyz unit normal
  vec4 uv_pad;    // xy uv
  vec4 srgba;
};
layout(std430, binding = BINDING_POINTS_DECODE_OUTPUT) writeonly buffer Decoded { DecodedPoint decoded[]; };

uniform uint point_count;
uniform uint level;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= point_count) return;
  uint b = i * uint(POINT_RECORD_WORDS);
  Point p = decode_point(words[b], words[b + 1u], words[b + 2u], words[b + 3u], words[b + 4u]);
  float cells = float(1u << level);
  decoded[i].position = vec4((vec3(p.cell) + 0.5) / cells * 2.0 - 1.0, float(p.material));
  decoded[i].normal = vec4(p.normal, 0.0);
  decoded[i].uv_pad = vec4(p.uv, 0.0, 0.0);
  decoded[i].srgba = p.srgba;
}
