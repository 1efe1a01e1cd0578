// Where a pixel ray meets a voxel's surface (issue 26): the part of the ray inside both the voxel's cube and the
// slab of half-thickness `surface_slab_cells` around its surface plane (the plane normal to the point's normal,
// offset from the cell centre by the point's surface offset: point_record.glsl). The voxel is set wherever the
// mesh touches the cube, but the surface lies near that plane: a ray that crosses the cube without coming near
// the plane (past a corner of the cube at the silhouette, or in front of the surface where a cube juts out of
// it) does not see this voxel's surface, and the march goes on to the next cell. The filter and the ray tracer
// ask this of every occupied cell they reach, and the billboard and resolve passes draw the same span, so every
// mode covers the same pixels.
//
// surface_slab_cells <= 0 draws the whole cube (a level without surface offsets, whose planes pass through the
// cell centres, or RenderSettings::surface_slab_cells = 0).
//
// Needs pixel_ray.glsl first (ray_box).
#include "point_fetch.glsl"

uniform float surface_slab_cells;  // half-thickness of the slab, in cells of the drawn level; <= 0: the cube

// t in [span.x, span.y] where the ray origin + t direction is inside the cube [centre - half_cube, centre +
// half_cube] and within `half_slab` of the plane dot(x - centre, normal) = offset (normalized units); span.x >
// span.y where there is no such t. half_slab <= 0: the cube alone.
vec2 voxel_surface_span(vec3 origin, vec3 direction, vec3 centre, float half_cube, vec3 normal, float offset,
                        float half_slab) {
  vec2 span = ray_box(origin, 1.0 / direction, centre - half_cube, centre + half_cube);
  if (half_slab <= 0.0) return span;
  // Signed distance from the plane along the ray: s0 + s1 t.
  float s0 = dot(origin - centre, normal) - offset;
  float s1 = dot(direction, normal);
  // A ray parallel to the plane (s1 = 0) gives +-inf bounds: all of it or none of it, as |s0| says.
  float t_a = (-half_slab - s0) / s1, t_b = (half_slab - s0) / s1;
  if (isnan(t_a) || isnan(t_b)) return abs(s0) <= half_slab ? span : vec2(1.0, 0.0);
  return vec2(max(span.x, min(t_a, t_b)), min(span.y, max(t_a, t_b)));
}

// Whether the ray meets the surface of point `id` in cell `cell` of the drawn level after the near plane (the
// filter's and the ray tracer's test of an occupied cell; exact cube and slab: the drawing passes allow a
// little more, so that they never refuse what these accepted).
bool ray_meets_voxel_surface(uint id, uvec3 cell, vec3 origin, vec3 direction) {
  if (surface_slab_cells <= 0.0) return true;
  uint word = texelFetch(point_surface, int(id)).r;
  vec3 centre = (vec3(cell) + 0.5) * cell_size - 1.0;
  float offset = decode_surface_offset(word) * surface_offset_unit * cell_size;
  vec2 span = voxel_surface_span(origin, direction, centre, 0.5 * cell_size, decode_surface_normal(word), offset,
                                 surface_slab_cells * cell_size);
  return span.x <= span.y && span.y >= ray_t_near;
}
