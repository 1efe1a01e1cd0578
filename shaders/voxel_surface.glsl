// Where this fragment's pixel ray meets a voxel, for the billboard and resolve passes. The billboard quad
// covers the cube's projected extent; this trims it to the pixels whose ray crosses the voxel's surface span
// (surface_slab.glsl: the cube, cut to a slab around the surface plane), so neighbouring billboards meet without
// gaps, and every mode covers exactly the pixels whose ray meets a visible voxel's surface.
// The depth is where the ray crosses the voxel's surface element (the plane normal to the voxel's normal, offset
// from the cell centre by the point's surface offset), kept inside that span: the surface passes through the cell
// near that plane, so the depth is a fraction of a cell from the source surface, where the cube's front face is
// up to a diagonal off. Needs pixel_ray.glsl, gbuffer_outputs.glsl and instance_table.glsl included first.

#include "surface_slab.glsl"

uniform mat4 projection;

// One placement of the voxels: its transforms, object id and tint.
struct VoxelPlacement {
  mat4 model_view;
  mat3 normal_to_view;
  uint object_id;
  vec3 tint;       // linear, multiplies the point's colour
  vec2 smoothing;  // Eq. 1's distance unit and depth tolerance
  uint material_base;  // its object's first slot in the frame's material table (NO_MATERIAL: none)
};

// Instance `i` of the frame's instance table.
VoxelPlacement placement_of(uint i) {
  FrameInstance instance = frame_instances[i];
  return VoxelPlacement(instance.model_view, instance.normal_to_view, instance.ids.x, instance.tint.rgb,
                        instance.smoothing.xy, instance.ids.w);
}

// Writes the G-buffer for point `p` of `placement` at this fragment, whose pixel ray in the placement's
// normalized space is origin + t direction, or returns false if the ray misses its surface span (or meets it only
// before the near plane).
bool write_voxel_surface(VoxelPoint p, vec3 origin, vec3 direction, VoxelPlacement placement) {
  direction = nudge_direction(direction);
  // A thousandth of a cell larger, so rays through a shared face find one of the two cubes despite rounding
  // (normalized coordinates near 1 resolve 6e-8, which is 1e-4 of a cell at level 11), and so that a pixel the
  // filter's exact test gave this voxel (ray_meets_voxel_surface) is never refused here.
  float half_slab = surface_slab_cells > 0.0 ? (surface_slab_cells + 1e-3) * cell_size : 0.0;
  vec2 t = voxel_surface_span(origin, direction, p.centre, cell_size * (0.5 + 1e-3), p.normal, p.offset, half_slab);
  if (t.x > t.y || t.y < ray_t_near) return false;
  float t_enter = max(t.x, ray_t_near);
  // A ray parallel to the plane (denominator 0) gives +-inf or NaN; clamp sends it to the span's ends.
  float t_plane = (dot(p.centre - origin, p.normal) + p.offset) / dot(direction, p.normal);
  float t_surface = isnan(t_plane) ? t_enter : clamp(t_plane, t_enter, t.y);
  vec3 surface = origin + direction * t_surface;
  vec4 view = placement.model_view * vec4(surface, 1.0);
  vec4 clip = projection * view;
  // Reversed Z with GL_ZERO_TO_ONE clipping (camera.h projection_matrix): window depth = NDC z = near / depth.
  gl_FragDepth = clamp(clip.z / clip.w, 0.0, 1.0);
  gbuffer_albedo = vec4(srgb_to_linear(p.srgb) * placement.tint, 1.0);
  gbuffer_position = vec4(view.xyz, -view.z);
  gbuffer_normal = vec4(normalize(placement.normal_to_view * p.normal), GBUFFER_VOXEL);
  gbuffer_object = placement.object_id;
  gbuffer_smoothing = placement.smoothing;
  gbuffer_material = gbuffer_material_slot(placement.material_base, p.material);
  return true;
}
