// The ray of one pixel in the object's normalized space [-1,1]^3, shared by every pass that marches
// (the SSBVB filter, the SVO ray tracer, the billboard and resolve fragments), so that all of them see
// the same ray through the same pixel centre.
//
// The matrices are computed on the CPU in double precision from the camera-relative model-view, so an
// object far from the world origin gives the same rays as at the origin (DESIGN.md, "Coordinates").

// The pixel's ray is built from the view frustum's shape and the inverse of the model-view rotation, not
// by unprojecting through inverse(projection * model_view): with a near plane 1e-5 of the far one, that
// inverse loses ~1% to cancellation in float and its rays leave the pixels the rasterizer covers.
uniform mat3 view_to_normalized;  // inverse of model_view's upper 3x3 (double on the CPU)
uniform vec2 frustum_tan;         // tan(fov_y / 2) * aspect, tan(fov_y / 2)
uniform float far_plane;          // view-space distance of the far plane
uniform vec3 camera_normalized;   // the eye in normalized object space
uniform ivec2 viewport_size;
uniform float ray_t_near;         // t of the near plane along these rays: near / far
// Compute passes run over the object's screen rectangle only: [pixel_rect.xy, pixel_rect.zw).
uniform ivec4 pixel_rect;

// The pixel of this invocation of a compute pass dispatched over pixel_rect, or ivec2(-1) outside it.
ivec2 rect_pixel(uvec2 invocation) {
  ivec2 pixel = ivec2(invocation) + pixel_rect.xy;
  return all(lessThan(pixel, pixel_rect.zw)) ? pixel : ivec2(-1);
}

// origin = the eye; direction = eye -> the far plane through `pixel_centre` (window coordinates, e.g.
// gl_FragCoord.xy), not normalized: t = 1 is the far plane.
void pixel_ray(vec2 pixel_centre, out vec3 origin, out vec3 direction) {
  vec2 ndc = pixel_centre / vec2(viewport_size) * 2.0 - 1.0;
  origin = camera_normalized;
  direction = view_to_normalized * (vec3(ndc * frustum_tan, -1.0) * far_plane);
}

// Entry and exit t of the ray with the axis-aligned box [lo, hi]; entry > exit when it misses.
// Zero direction components give +-inf slabs (IEEE), handled by the min/max order; a ray lying in a
// slab plane (0 * inf = NaN) is avoided by the caller nudging exact zeros (see nudge_direction).
vec2 ray_box(vec3 origin, vec3 inv_direction, vec3 lo, vec3 hi) {
  vec3 t0 = (lo - origin) * inv_direction;
  vec3 t1 = (hi - origin) * inv_direction;
  vec3 tmin = min(t0, t1);
  vec3 tmax = max(t0, t1);
  return vec2(max(max(tmin.x, tmin.y), tmin.z), min(min(tmax.x, tmax.y), tmax.z));
}

// Replaces direction components of magnitude below 2^-40 by +-2^-40 (keeping the sign), so 1/d is
// finite, a slab test never multiplies 0 by inf, and the DDA never divides by zero; the ray then moves
// less than 2^-40 per unit t along that axis, far below a cell at any level.
vec3 nudge_direction(vec3 d) {
  const float tiny = 9.094947e-13;  // 2^-40
  return vec3(abs(d.x) < tiny ? (d.x < 0.0 ? -tiny : tiny) : d.x,
              abs(d.y) < tiny ? (d.y < 0.0 ? -tiny : tiny) : d.y,
              abs(d.z) < tiny ? (d.z < 0.0 ? -tiny : tiny) : d.z);
}
