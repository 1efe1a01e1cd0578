// A billboard (paper 3.2, Listing 3): the screen-aligned rectangle over the projected extent of a voxel's cube
// (the bounding rectangle of its 8 projected corners, half a pixel wider, so billboards of neighbouring voxels
// leave no gap) and the depth of its nearest corner, for every way of drawing billboards (the geometry shader, point
// sprites, pulled quads); the fragment shader then trims it to the voxel. Also where a point comes from
// (billboard.vert's id_source): the level's points, every SSBVB slot, or the voxels the filter found.
// Needs pixel_ray.glsl and instance_table.glsl included first.
#include "point_fetch.glsl"
#include "ssbvb_slot.glsl"

layout(std430, binding = BINDING_FILLED_PIXELS) readonly buffer FilledPixels { uint filled_pixels[]; };
layout(std430, binding = BINDING_BILLBOARD_STATS) buffer BillboardStats { uint billboards_emitted; };
uniform int id_source;       // 0: the level's points, 1: every SSBVB slot, 2: the voxels found
uniform int instance_base;   // id_source 0: the first instance of the draw
uniform mat4 projection;
uniform float backface_cos;  // drop voxels whose normal faces away further than this (cosine, e.g. -0.3)
uniform bool count_billboards;

// Point `index` of the draw's source; `copy` counts the copies of an instanced points-mode draw.
void billboard_point(int index, int copy, out uint point, out uint instance, out uvec3 cell) {
  if (id_source == 0) {
    point = uint(index);
    instance = uint(instance_base + copy);
    cell = fetch_point_cell(point);
    return;
  }
  // An empty slot (the W x H draw) is dropped by billboard_of before its instance or cell is used.
  uvec4 slot = slots[id_source == 1 ? index : int(filled_pixels[index])];
  point = slot.x;
  instance = slot.y;
  cell = slot_cell(slot);
}

struct Billboard {
  vec2 lo, hi;  // NDC
  float z;      // window depth of the nearest corner (reversed Z: the largest)
};

// The billboard of `point`, or false when it is dropped: an empty slot, a voxel facing away beyond backface_cos,
// or a rectangle wholly off screen. With `count`, counts the billboard kept (count_billboards).
bool billboard_of(uint point, uint instance, uvec3 cell, bool count, out Billboard b) {
  b = Billboard(vec2(0.0), vec2(0.0), 0.0);
  if (point == EMPTY_POINT) return false;
  mat4 model_view = frame_instances[instance].model_view;
  VoxelPoint p = fetch_point(point, cell);
  vec3 centre = (model_view * vec4(p.centre, 1.0)).xyz;
  vec3 normal = normalize(frame_instances[instance].normal_to_view * p.normal);
  if (dot(normal, normalize(-centre)) < backface_cos) return false;

  // The 8 corners in clip space from the centre and the three projected half edges: additions only.
  mat4 mvp = projection * model_view;
  vec4 clip_centre = mvp * vec4(p.centre, 1.0);
  vec4 half_x = mvp[0] * (0.5 * cell_size), half_y = mvp[1] * (0.5 * cell_size), half_z = mvp[2] * (0.5 * cell_size);
  vec2 lo = vec2(1e30), hi = vec2(-1e30);
  float z_near = 0.0;
  bool unbounded = false;
  for (int i = 0; i < 8; ++i) {
    vec4 clip = clip_centre + ((i & 1) != 0 ? half_x : -half_x) + ((i & 2) != 0 ? half_y : -half_y) +
                ((i & 4) != 0 ? half_z : -half_z);
    // A cube reaching behind the eye (the eye in or beside it) has no bounded projection: its billboard
    // covers the viewport, and the fragment shader keeps the pixels whose rays meet it.
    if (clip.w <= 0.0) {
      unbounded = true;
      break;
    }
    vec3 ndc = clip.xyz / clip.w;
    lo = min(lo, ndc.xy);
    hi = max(hi, ndc.xy);
    z_near = max(z_near, ndc.z);
  }
  if (unbounded) {
    lo = vec2(-1.0);
    hi = vec2(1.0);
    z_near = 1.0;
  }
  vec2 margin = 1.0 / vec2(viewport_size);  // half a pixel in NDC
  lo -= margin;
  hi += margin;
  if (any(greaterThan(lo, vec2(1.0))) || any(lessThan(hi, vec2(-1.0)))) return false;
  if (count && count_billboards) atomicAdd(billboards_emitted, 1u);
  b = Billboard(lo, hi, clamp(z_near, 0.0, 1.0));
  return true;
}
