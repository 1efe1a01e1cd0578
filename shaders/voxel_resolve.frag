#version 450
// The voxel of each pixel's slot into the G-buffer, with the same surface a billboard gives it (voxel_surface.glsl):
// the `raytrace` mode's G-buffer (the ray tracer fills the slots), and the SSBVB's billboards drawn by their slots
// (RenderSettings::billboards_via slots): a billboard writes exactly the pixels whose slot holds its voxel, so
// visiting those pixels gives the same G-buffer as rasterizing the billboards. Drawn with one level's points bound
// over the instance's rectangle (raytrace, instance_rect.vert) or the group's tiles where its filter found voxels
// (ssbvb, tile_quad.vert); a slot of another level (another group) is left alone.
#include "pixel_ray.glsl"
#include "gbuffer_outputs.glsl"
#include "instance_table.glsl"
#include "voxel_surface.glsl"
#include "ssbvb_slot.glsl"
#include "screen_tiles.glsl"
uniform int group_begin;  // the instances whose slots this draw resolves: [group_begin, group_end)
uniform int group_end;
void main() {
  ivec2 pixel = ivec2(gl_FragCoord.xy);
  uvec4 slot = slots[pixel.y * viewport_size.x + pixel.x];
  if (slot.x == EMPTY_POINT || slot.y < uint(group_begin) || slot.y >= uint(group_end)) discard;
  vec3 origin, direction;
  instance_pixel_ray(slot.y, gl_FragCoord.xy, origin, direction);
  if (!write_voxel_surface(fetch_point(slot.x, slot_cell(slot)), origin, direction, placement_of(slot.y))) discard;
  drawn_tiles[screen_tile(pixel)] = 1u;
}
