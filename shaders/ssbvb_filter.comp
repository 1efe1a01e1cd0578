#version 450
// The voxel filter (paper 4.2.2 step 3, Listing 1): for every pixel the proxy covers, march the lookup table
// from the proxy entry and put the first voxel hit into that pixel's SSBVB slot. Every slot of the instance's
// screen rectangle is written, so a pixel without a hit is empty whatever an earlier instance left there.
//
// The proxy only tells where to start: a ray that leaves the proxy without a hit goes on to the exit of
// the object's box, so a voxel behind a proxy concavity is still found. When the nearest proxy face is a
// back face, or the eye may be inside the proxy at all (trust_front_faces false), the ray starts at the near plane.
//
// Batched (INSTANCE_BATCHES): one dispatch for the instances [group_begin, group_end) of the frame's instance
// table (one package at one level, in one layer of non-overlapping rectangles), over a list of 8x8 tiles
// that covers their rectangles. The pre-pass entry says which instance's proxy covers the pixel; pixels of
// another group's instance are left to that group's dispatch, and pixels no proxy covers get an empty slot
// (no billboard of this layer reaches a pixel outside its rectangles, so stale slots there are never read).
// A hit is written with its instance (slot_instances) and appended as (instance, point) to this group's
// part of the filled list, whose indirect draw command is filled_draws[group_draw]. Whether front faces are
// trusted is each instance's (the instance table's ids.z).
#include "pixel_ray.glsl"
#include "lookup_march.glsl"
#include "march_stats.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

// xyz normalized entry, w: +1 front face, -1 back face, 0 none. An image, as in the paper's Listing 1:
// llvmpipe's sampler path costs as much as the whole march here.
layout(rgba32f, binding = 0) readonly uniform image2D proxy_entry;
layout(std430, binding = 2) writeonly buffer Ssbvb { uint slots[]; };
// The filled slots' ids, appended in any order, and the indirect draw command whose vertex count they
// advance: the billboard pass then runs once per filled slot instead of once per pixel (DESIGN.md,
// "Measured on these machines"). Only written when `append_filled` is set.
layout(std430, binding = 7) writeonly buffer FilledSlots { uint filled_ids[]; };
#ifdef INSTANCE_BATCHES
// One indirect draw command (vertex count, instances, first vertex, base instance) per group of the frame.
struct DrawCommand {
  uint vertex_count, instance_count, first_vertex, base_instance;
};
layout(std430, binding = 8) buffer FilledDraws { DrawCommand filled_draws[]; };
#else
layout(std430, binding = 8) buffer FilledDraw { uint filled_count, instance_count, first_vertex, base_instance; };
#endif
// A bit per point of the level, cleared each frame: a voxel that several pixels found is appended once, so
// a coarse level whose cells cover many pixels draws each billboard once, not once per pixel (the slots
// still decide which pixels it writes).
layout(std430, binding = 9) buffer AppendedPoints { uint appended_bits[]; };
uniform bool append_filled;
// False where the eye may be inside the proxy (the renderer then draws its back faces): a front face nearest on
// a ray then does not prove that the ray was outside the proxy before it (a decimated proxy can hold folded
// triangles lying in its surface, facing in), so every ray starts at the near plane. Batched: ids.z of the instance.
#ifndef INSTANCE_BATCHES
uniform bool trust_front_faces;
#endif
#ifdef INSTANCE_BATCHES
#include "instance_table.glsl"
layout(std430, binding = 6) readonly buffer FilterTiles { uvec2 filter_tiles[]; };
layout(std430, binding = 11) writeonly buffer SlotInstances { uint slot_instances[]; };
layout(std430, binding = 12) writeonly buffer FilledPairs { uvec2 filled_pairs[]; };
uniform int tile_base;
uniform int tile_count;
uniform int group_begin;
uniform int group_end;
uniform int group_draw;
// The dispatch is (min(tiles, 32768), rows) groups: tile = tile_base + y * 32768 + x.
const uint kTilesPerRow = 32768u;
#endif

void main() {
#ifdef INSTANCE_BATCHES
  uint tile = gl_WorkGroupID.y * kTilesPerRow + gl_WorkGroupID.x;
  if (tile >= uint(tile_count)) return;
  ivec2 pixel = ivec2(filter_tiles[tile_base + int(tile)] * 8u + gl_LocalInvocationID.xy);
  if (any(greaterThanEqual(pixel, viewport_size))) return;
  int slot = pixel.y * viewport_size.x + pixel.x;
  vec4 entry = imageLoad(proxy_entry, pixel);
  int instance = int(abs(entry.w)) - 1;
  if (entry.w != 0.0 && (instance < group_begin || instance >= group_end)) return;
  // An entry outside its instance's rectangle is left from an earlier frame (this frame's pre-passes clear and
  // write only inside their rectangles): no billboard of this layer reaches the pixel.
  if (entry.w != 0.0) {
    ivec4 rect = frame_instances[instance].rect;
    if (any(lessThan(pixel, rect.xy)) || any(greaterThanEqual(pixel, rect.zw))) return;
  }
  slots[slot] = LOOKUP_EMPTY;
  if (entry.w == 0.0) return;
  vec3 origin, direction;
  instance_pixel_ray(uint(instance), vec2(pixel) + 0.5, origin, direction);
#else
  ivec2 pixel = rect_pixel(gl_GlobalInvocationID.xy);
  if (pixel.x < 0) return;
  int slot = pixel.y * viewport_size.x + pixel.x;
  slots[slot] = LOOKUP_EMPTY;
  vec4 entry = imageLoad(proxy_entry, pixel);
  if (entry.w == 0.0) return;

  vec3 origin, direction;
  pixel_ray(vec2(pixel) + 0.5, origin, direction);
#endif
  direction = nudge_direction(direction);
  vec2 box = ray_box(origin, 1.0 / direction, vec3(-1.0), vec3(1.0));
  float t_begin = max(box.x, ray_t_near);
#ifdef INSTANCE_BATCHES
  const bool trust_front = frame_instances[instance].ids.z != 0u;
#else
  const bool trust_front = trust_front_faces;
#endif
  if (entry.w > 0.0 && trust_front) {
    // Back off a cell and a half from the rasterized entry: it is interpolated, the proxy encloses every
    // voxel by a margin, and starting a little early only costs empty steps.
    float cells_per_t = length(direction) * 0.5 * float(lookup_grid_cells);
    float t_entry = dot(entry.xyz - origin, direction) / dot(direction, direction);
    t_begin = max(t_begin, t_entry - 1.5 / cells_per_t);
  }
  float t_end = min(box.y, 1.0);
  if (t_begin > t_end) return;

  MarchHit hit = march_lookup(origin, direction, t_begin, t_end);
  if (hit.point == LOOKUP_EMPTY) return;
  slots[slot] = hit.point;
#ifdef INSTANCE_BATCHES
  slot_instances[slot] = uint(instance);
  uint first_bit = frame_instances[instance].ids.y;
  bool first = true;
  if (first_bit != 0xFFFFFFFFu) {
    uint n = first_bit + hit.point, bit = 1u << (n & 31u);
    first = (atomicOr(appended_bits[n >> 5], bit) & bit) == 0u;
  }
  // first_vertex of the command is this group's part of the list (billboard.vert reads gl_VertexID).
  if (first) {
    uint entry_index = filled_draws[group_draw].first_vertex + atomicAdd(filled_draws[group_draw].vertex_count, 1u);
    filled_pairs[entry_index] = uvec2(instance, hit.point);
  }
#else
  if (append_filled) {
    uint bit = 1u << (hit.point & 31u);
    if ((atomicOr(appended_bits[hit.point >> 5], bit) & bit) == 0u) filled_ids[atomicAdd(filled_count, 1u)] = hit.point;
  }
#endif
  if (count_steps) record_march(hit.steps);
}
