#version 450
// Two triangles over one 8x8 tile of the screen per instance, for the passes that run only where there is
// something (screen_tiles.glsl): tile gl_InstanceID of the screen (`tile_list` false), or of the plan's filter tiles
// from `tile_base` (true). A tile without the mark that `marks` names (0: something was drawn in it this frame;
// 1: this layer's filter found voxels in it) collapses to nothing.
#include "screen_tiles.glsl"
layout(std430, binding = BINDING_FILTER_TILES) readonly buffer FilterTiles { uvec2 filter_tiles[]; };
uniform bool tile_list;
uniform int tile_base;
uniform int marks;
uniform ivec2 screen_size;
void main() {
  ivec2 tile = tile_list ? ivec2(filter_tiles[tile_base + gl_InstanceID])
                         : ivec2(gl_InstanceID % tiles_per_row, gl_InstanceID / tiles_per_row);
  int t = tile.y * tiles_per_row + tile.x;
  bool marked = marks == 0 ? drawn_tiles[t] != 0u : hit_tiles[t] == layer_stamp;
  const ivec2 corners[6] = ivec2[6](ivec2(0, 0), ivec2(1, 0), ivec2(0, 1), ivec2(1, 0), ivec2(1, 1), ivec2(0, 1));
  vec2 pixel = vec2(min((tile + corners[gl_VertexID]) * 8, screen_size));
  gl_Position = marked ? vec4(pixel / vec2(screen_size) * 2.0 - 1.0, 0.0, 1.0) : vec4(0.0);
}
