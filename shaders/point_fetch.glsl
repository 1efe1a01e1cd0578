// The voxel points of the drawn level as the passes read them (runtime/include/vxp/runtime/gpu_point_cloud.h): a
// point's surface word, and its colour and material where the level's points differ in them, from buffer
// textures; its position from its cell, which the caller knows. GpuPointCloud::bind sets these.
#include "gpu_contracts.glsl"
#include "point_record.glsl"

layout(binding = UNIT_POINT_SURFACE) uniform usamplerBuffer point_surface;
layout(binding = UNIT_POINT_COLOUR) uniform usamplerBuffer point_colour;      // points_coloured only
layout(binding = UNIT_POINT_MATERIAL) uniform usamplerBuffer point_material;  // points_with_materials only
layout(binding = UNIT_POINT_CELLS) uniform usamplerBuffer point_cells;        // the points mode only
uniform bool points_coloured;
uniform bool points_with_materials;
uniform vec3 points_uniform_srgb;
uniform uint points_uniform_material;
uniform float cell_size;            // edge of a cell of the drawn level, normalized units (2 / 2^level)
uniform float surface_offset_unit;  // cells per unit of a surface word's offset

struct VoxelPoint {
  vec3 centre;   // normalized object space
  vec3 normal;
  vec3 srgb;
  float offset;  // of the surface plane from the centre along the normal, normalized units
  uint material;
};

VoxelPoint fetch_point(uint id, uvec3 cell) {
  uint word = texelFetch(point_surface, int(id)).r;
  VoxelPoint p;
  p.centre = (vec3(cell) + 0.5) * cell_size - 1.0;
  p.normal = decode_surface_normal(word);
  p.offset = decode_surface_offset(word) * surface_offset_unit * cell_size;
  p.srgb = points_coloured ? decode_rgb565(texelFetch(point_colour, int(id)).r) : points_uniform_srgb;
  p.material = points_with_materials ? texelFetch(point_material, int(id)).r : points_uniform_material;
  return p;
}

// The cell of point `id` (the points mode, which draws points with no lookup).
uvec3 fetch_point_cell(uint id) { return texelFetch(point_cells, int(id)).xyz; }
