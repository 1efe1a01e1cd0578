#version 450
// The voxel filter (paper 4.2.2 step 3, Listing 1): for every pixel the proxy covers, march the lookup table
// from the proxy entry and put the first voxel hit into that pixel's SSBVB slot. Every slot of the instance's
// screen rectangle is written, so a pixel without a hit is empty whatever an earlier instance left there.
//
// The proxy only tells where to start: a ray that leaves the proxy without a hit goes on to the exit of
// the object's box, so a voxel behind a proxy concavity is still found. When the nearest proxy face is a
// back face, or the eye may be inside the proxy at all (trust_front_faces false), the ray starts at the near plane.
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
layout(std430, binding = 8) buffer FilledDraw { uint filled_count, instance_count, first_vertex, base_instance; };
// A bit per point of the level, cleared each frame: a voxel that several pixels found is appended once, so
// a coarse level whose cells cover many pixels draws each billboard once, not once per pixel (the slots
// still decide which pixels it writes).
layout(std430, binding = 9) buffer AppendedPoints { uint appended_bits[]; };
uniform bool append_filled;
// False where the eye may be inside the proxy (the renderer then draws its back faces): a front face nearest on
// a ray then does not prove that the ray was outside the proxy before it (a decimated proxy can hold folded
// triangles lying in its surface, facing in), so every ray starts at the near plane.
uniform bool trust_front_faces;

void main() {
  ivec2 pixel = rect_pixel(gl_GlobalInvocationID.xy);
  if (pixel.x < 0) return;
  int slot = pixel.y * viewport_size.x + pixel.x;
  slots[slot] = LOOKUP_EMPTY;
  vec4 entry = imageLoad(proxy_entry, pixel);
  if (entry.w == 0.0) return;

  vec3 origin, direction;
  pixel_ray(vec2(pixel) + 0.5, origin, direction);
  direction = nudge_direction(direction);
  vec2 box = ray_box(origin, 1.0 / direction, vec3(-1.0), vec3(1.0));
  float t_begin = max(box.x, ray_t_near);
  if (entry.w > 0.0 && trust_front_faces) {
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
  if (append_filled) {
    uint bit = 1u << (hit.point & 31u);
    if ((atomicOr(appended_bits[hit.point >> 5], bit) & bit) == 0u) filled_ids[atomicAdd(filled_count, 1u)] = hit.point;
  }
  if (count_steps) record_march(hit.steps);
}
