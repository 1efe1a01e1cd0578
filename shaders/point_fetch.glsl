// The voxel points of the drawn level as the billboard and resolve passes read them: straight from the
// package's packed 20-byte records (point_record.glsl) in a buffer texture, decoded where they are used.
// Keeping the records packed holds 3.2x more points in the same memory than decoded floats, and a buffer
// texture may be larger than a shader storage block (128 MiB on llvmpipe, 26.8M points as texels).
#include "gpu_contracts.glsl"
#include "point_record.glsl"

layout(binding = UNIT_POINT_RECORDS) uniform usamplerBuffer point_records;  // POINT_RECORD_WORDS texels a point
uniform float cell_size;  // edge of a cell of the drawn level, normalized units (2 / 2^level)

struct VoxelPoint {
  vec3 centre;  // normalized object space
  vec3 normal;
  vec3 srgb;
};

VoxelPoint fetch_point(uint id) {
  int b = int(id) * POINT_RECORD_WORDS;
  Point p = decode_point(texelFetch(point_records, b).r, texelFetch(point_records, b + 1).r,
                         texelFetch(point_records, b + 2).r, texelFetch(point_records, b + 3).r,
                         texelFetch(point_records, b + 4).r);
  return VoxelPoint((vec3(p.cell) + 0.5) * cell_size - 1.0, p.normal, p.srgba.rgb);
}
