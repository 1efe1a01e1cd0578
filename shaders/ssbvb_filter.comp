#version 450
// The voxel filter (paper 4.2.2 step 3, Listing 1): for every pixel a proxy covers, march the lookup table from
// the proxy entry and put the first voxel hit into that pixel's SSBVB slot.
//
// The proxy only tells where to start: a ray that leaves the proxy without a hit goes on to the exit of
// the object's box, so a voxel behind a proxy concavity is still found. When the nearest proxy face is a
// back face, or the eye may be inside the proxy at all (the instance does not trust front faces), the ray starts
// at the near plane.
//
// One dispatch per group of the frame plan (runtime/src/frame_plan.h): the instances [group_begin, group_end) of
// the frame's instance table (one package at one level, in one layer of non-overlapping rectangles), over a list
// of 8x8 tiles that covers their rectangles. The pre-pass entry says which instance's proxy covers the pixel;
// pixels of another group's instance are left to that group's dispatch, and pixels no proxy covers get an empty
// slot (no billboard of this layer reaches a pixel outside its rectangles, so stale slots there are never read).
// A hit is written with its instance (slot_instances) and, with `append_filled`, appended as (instance, point)
// to this group's part of the filled list, whose indirect draw command is filled_draws[group_draw]: the
// billboard pass then runs once per filled slot instead of once per pixel (DESIGN.md, "Measured on these
// machines").
#include "pixel_ray.glsl"
#include "lookup_march.glsl"
#include "march_stats.glsl"
#include "instance_table.glsl"

layout(local_size_x = FILTER_TILE_PIXELS, local_size_y = FILTER_TILE_PIXELS) in;

// xyz normalized entry, w: +-(1 + instance), + for a front face, - for a back face, 0 none. An image, as in the
// paper's Listing 1: llvmpipe's sampler path costs as much as the whole march here.
layout(rgba32f, binding = IMAGE_PROXY_ENTRY) readonly uniform image2D proxy_entry;
layout(std430, binding = BINDING_SSBVB_SLOTS) writeonly buffer Ssbvb { uint slots[]; };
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
layout(std430, binding = BINDING_SLOT_INSTANCES) writeonly buffer SlotInstances { uint slot_instances[]; };
layout(std430, binding = BINDING_FILLED_PAIRS) writeonly buffer FilledPairs { uvec2 filled_pairs[]; };
uniform bool append_filled;  // false for the paper's W x H draw, which reads every slot
uniform int tile_base;
uniform int tile_count;
uniform int group_begin;
uniform int group_end;
uniform int group_draw;

void main() {
  uint tile = gl_WorkGroupID.y * uint(FILTER_TILES_PER_ROW) + gl_WorkGroupID.x;
  if (tile >= uint(tile_count)) return;
  ivec2 pixel = ivec2(filter_tiles[tile_base + int(tile)] * uint(FILTER_TILE_PIXELS) + gl_LocalInvocationID.xy);
  if (any(greaterThanEqual(pixel, viewport_size))) return;
  int slot = pixel.y * viewport_size.x + pixel.x;
  vec4 entry = imageLoad(proxy_entry, pixel);
  int instance = int(abs(entry.w)) - 1;
  if (entry.w != 0.0 && (instance < group_begin || instance >= group_end)) return;
  // An entry outside its instance's rectangle is left from an earlier layer or frame (the pre-passes clear and
  // write only inside their rectangles): no billboard of this layer reaches the pixel.
  if (entry.w != 0.0) {
    ivec4 rect = frame_instances[instance].rect;
    if (any(lessThan(pixel, rect.xy)) || any(greaterThanEqual(pixel, rect.zw))) return;
  }
  slots[slot] = LOOKUP_EMPTY;
  if (entry.w == 0.0) return;
  vec3 origin, direction;
  instance_pixel_ray(uint(instance), vec2(pixel) + 0.5, origin, direction);
  direction = nudge_direction(direction);
  vec2 box = ray_box(origin, 1.0 / direction, vec3(-1.0), vec3(1.0));
  float t_begin = max(box.x, ray_t_near);
  // False where the eye may be inside the proxy (the renderer then draws its back faces): a front face nearest
  // on a ray then does not prove that the ray was outside the proxy before it (a decimated proxy can hold folded
  // triangles lying in its surface, facing in), so every ray starts at the near plane.
  const bool trust_front = frame_instances[instance].ids.z != 0u;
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
  slot_instances[slot] = uint(instance);
  if (append_filled) {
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
  }
  if (count_steps) record_march(hit.steps);
}
