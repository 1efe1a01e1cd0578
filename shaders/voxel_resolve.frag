#version 450
// The `raytrace` mode's G-buffer: the ray tracer found each pixel's voxel (its slot); this writes it with the same
// surface as a billboard would, so the modes differ only in how they find the voxel. Drawn per instance, over the
// instance's screen rectangle (the slots outside it may hold an earlier instance's voxels).
#include "pixel_ray.glsl"
#include "gbuffer_outputs.glsl"
#include "instance_table.glsl"
#include "voxel_surface.glsl"
#include "ssbvb_slot.glsl"
uniform int resolve_instance;  // its entry in the frame's instance table
void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  uvec4 slot = slots[pixel.y * viewport_size.x + pixel.x];
  if (slot.x == EMPTY_POINT) discard;
  vec3 origin, direction;
  instance_pixel_ray(uint(resolve_instance), gl_FragCoord.xy, origin, direction);
  if (!write_voxel_surface(fetch_point(slot.x, slot_cell(slot)), origin, direction,
                           placement_of(uint(resolve_instance))))
    discard;
}
