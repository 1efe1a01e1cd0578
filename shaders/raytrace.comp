#version 450
// The `raytrace` mode (DESIGN.md, "Baselines"; the paper's Table 2 comparator): every pixel traverses
// the sparse voxel octree from the eye (svo_traversal.glsl) with no proxy, and writes the first cell whose surface
// it meets (surface_slab.glsl, as the filter asks) into the slot buffer the SSBVB filter fills, so the G-buffer and
// shading passes after it are the ones every mode shares.
#include "pixel_ray.glsl"
#include "surface_slab.glsl"
#define SVO_ACCEPTS(point, cell, origin, direction) ray_meets_voxel_surface(point, cell, origin, direction)
#include "svo_traversal.glsl"
#include "march_stats.glsl"
#include "ssbvb_slot.glsl"

layout(local_size_x = 8, local_size_y = 8) in;

uniform uint slot_instance;  // the instance's entry in the frame's instance table, for the slots

void main() {
  // Pixels outside the object's screen rectangle are not traced (nor read: the resolve pass is scissored).
  ivec2 pixel = rect_pixel(gl_GlobalInvocationID.xy);
  if (pixel.x < 0) return;
  vec3 origin, direction;
  pixel_ray(vec2(pixel) + 0.5, origin, direction);
  uint point_id, steps;
  uvec3 cell;
  float t_hit;
  // t from the near plane to the far plane (t = 1), as the filter marches.
  bool hit = svo_first_hit(origin, direction, ray_t_near, 1.0, point_id, cell, t_hit, steps);
  slots[pixel.y * viewport_size.x + pixel.x] = make_slot(hit ? point_id : EMPTY_POINT, slot_instance, cell);
  // As in the SSBVB filter: every pixel whose ray the traversal walked, so the two modes' counts compare.
  if (count_steps) record_march(steps, hit);
}
