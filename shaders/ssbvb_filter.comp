#version 450
// The voxel filter (paper 4.2.2 step 3, Listing 1): for every pixel a proxy covers, march the lookup table between
// where the pixel's ray enters the proxy and where it leaves it for the last time, and put the first voxel whose
// surface the ray meets (surface_slab.glsl: near its plane inside its cube) into the pixel's SSBVB slot. The proxy
// encloses every voxel, so no voxel lies on the ray before its first entry or after its last exit; between them
// the march skips the empty pages and blocks (a ray that leaves the proxy at a concavity and enters it again
// crosses the gap in a few steps). Where the ray starts inside the proxy (a back
// face lies before every front face: the near plane cuts the proxy), or no front face is there, it starts at the
// near plane.
//
// One dispatch per group of the frame plan (runtime/src/frame_plan.h): the instances [group_begin, group_end) of
// the frame's instance table (one package at one level, in one layer of non-overlapping rectangles), over a list
// of 8x8 tiles that covers their rectangles, of which it marches only the tiles the pre-pass marked. The pre-pass
// says which instance's proxy covers the pixel; pixels of another group's instance are left to that group's
// dispatch, and pixels of a marked tile that no proxy covers get an empty slot. Slots are read only in the tiles
// where the filter found a voxel (it marks them), so stale slots elsewhere are never read. With
// `append_filled` the first pixel to find a voxel appends itself to this group's part of the filled list, and counts
// itself in its indirect draw command, filled_draws[group_draw] (as a vertex, or as an instance for pulled quads):
// the billboard pass then draws each voxel found once, not once per pixel (DESIGN.md, "Measured on these machines").
#include "pixel_ray.glsl"
#include "surface_slab.glsl"
#define LOOKUP_MARCH_ACCEPTS(point, cell, origin, direction) \
  ray_meets_voxel_surface(point, uvec3(cell), origin, direction)
#include "lookup_march.glsl"
#include "march_stats.glsl"
#include "instance_table.glsl"
#include "ssbvb_slot.glsl"
#include "screen_tiles.glsl"

layout(local_size_x = FILTER_TILE_PIXELS, local_size_y = FILTER_TILE_PIXELS) in;

// The pre-pass (proxy_prepass.frag): x the linear depth of the nearest front face, y minus that of the farthest
// back face, z that of the nearest back face (+inf where none); the instance + 1 whose proxy covers the pixel (0:
// none). Images, as in the paper's Listing 1: llvmpipe's sampler path costs as much as the whole march here.
layout(rgba32f, binding = IMAGE_PROXY_SPAN) readonly uniform image2D proxy_span;
layout(r32ui, binding = IMAGE_PROXY_INSTANCE) readonly uniform uimage2D proxy_instance;
// One indirect draw command (vertex count, instances, first vertex, base instance) per group of the frame.
struct DrawCommand {
  uint vertex_count, instance_count, first_vertex, base_instance;
};
layout(std430, binding = BINDING_FILLED_DRAWS) buffer FilledDraws { DrawCommand filled_draws[]; };
// A bit per point of each instance of the layer, cleared each layer: a voxel that several pixels found is
// appended once, so a coarse level whose cells cover many pixels draws each billboard once, not once per pixel
// (the slots still decide which pixels it writes). An instance whose ids.y is ~0 has no bits: it appends every
// filled slot (the same frame, more billboards).
layout(std430, binding = BINDING_APPENDED_BITS) buffer AppendedPoints { uint appended_bits[]; };
layout(std430, binding = BINDING_FILTER_TILES) readonly buffer FilterTiles { uvec2 filter_tiles[]; };
layout(std430, binding = BINDING_FILLED_PIXELS) writeonly buffer FilledPixels { uint filled_pixels[]; };
uniform bool append_filled;     // false for the paper's W x H draw, which reads every slot
uniform bool count_instances;   // pulled quads: the draw counts instances (of 4 vertices each), not vertices
uniform uint filled_base;       // where the group's part of the filled list starts
uniform int tile_base;
uniform int tile_count;
uniform int group_begin;
uniform int group_end;
uniform int group_draw;

void main() {
  uint tile = gl_WorkGroupID.y * uint(FILTER_TILES_PER_ROW) + gl_WorkGroupID.x;
  if (tile >= uint(tile_count)) return;
  ivec2 pixel = ivec2(filter_tiles[tile_base + int(tile)] * uint(FILTER_TILE_PIXELS) + gl_LocalInvocationID.xy);
  // A tile no proxy of this layer covers is left alone: the slots and billboards read no slot there.
  if (any(greaterThanEqual(pixel, viewport_size)) || proxy_tiles[screen_tile(pixel)] != layer_stamp) return;
  int slot = pixel.y * viewport_size.x + pixel.x;
  int instance = int(imageLoad(proxy_instance, pixel).x) - 1;
  if (instance >= 0 && (instance < group_begin || instance >= group_end)) return;
  // An entry outside its instance's rectangle is left from an earlier frame (the pre-passes clear and write only
  // inside their rectangles): no billboard of this layer reaches the pixel.
  if (instance >= 0) {
    ivec4 rect = frame_instances[instance].rect;
    if (any(lessThan(pixel, rect.xy)) || any(greaterThanEqual(pixel, rect.zw))) return;
  }
  slots[slot].x = LOOKUP_EMPTY;
  if (instance < 0) return;
  vec3 span = imageLoad(proxy_span, pixel).xyz;
  const float kNone = uintBitsToFloat(0x7F800000u);  // +inf: no face of that kind on the pixel
  bool has_entry = span.x < kNone, has_exit = span.y < kNone;
  if (!has_entry && !has_exit) return;  // every face on it hidden behind what was drawn before

  vec3 origin, direction;
  instance_pixel_ray(uint(instance), vec2(pixel) + 0.5, origin, direction);
  direction = nudge_direction(direction);
  vec2 box = ray_box(origin, 1.0 / direction, vec3(-1.0), vec3(1.0));
  float t_begin = max(box.x, ray_t_near);
  float t_end = min(box.y, 1.0);
  // t = 1 at the far plane, so a linear depth d is at t = d / far_plane. Back off a cell and a half from either
  // face: their depths are interpolated, and a little more of the march only costs empty steps.
  float margin = 1.5 / (length(direction) * 0.5 * float(lookup_grid_cells));
  // The ray starts at the nearest front face where no back face lies before it. A back face nearer than every
  // front face means that the ray starts inside the proxy (the near plane cuts it, or a decimated proxy's folded
  // triangle lies in its surface facing in): the march then starts at the near plane.
  if (has_entry && span.z >= span.x) t_begin = max(t_begin, span.x / far_plane - margin);
  if (has_exit) t_end = min(t_end, -span.y / far_plane + margin);
  if (t_begin > t_end) return;

  MarchHit hit = march_lookup(origin, direction, t_begin, t_end);
  if (count_steps) record_march(hit.steps, hit.point != LOOKUP_EMPTY);
  if (hit.point == LOOKUP_EMPTY) return;
  slots[slot] = make_slot(hit.point, uint(instance), uvec3(hit.cell));
  hit_tiles[screen_tile(pixel)] = layer_stamp;
  if (append_filled) {
    uint first_bit = frame_instances[instance].ids.y;
    bool first = true;
    if (first_bit != 0xFFFFFFFFu) {
      uint n = first_bit + hit.point, bit = 1u << (n & 31u);
      first = (atomicOr(appended_bits[n >> 5], bit) & bit) == 0u;
    }
    if (first) {
      uint index = filled_base + (count_instances ? atomicAdd(filled_draws[group_draw].instance_count, 1u)
                                                  : atomicAdd(filled_draws[group_draw].vertex_count, 1u));
      filled_pixels[index] = uint(slot);
    }
  }
}
