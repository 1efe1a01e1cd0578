#version 450
// Test driver of svo_traversal.glsl (tests/runtime/svo_traversal_test.cpp): one ray per invocation from
// an SSBO, its first hit written back, and the first visit_capacity cells the walk looked at, so the
// C++ test can compare the GPU walk with a brute-force one and check the path's connectivity.
layout(local_size_x = 64) in;

layout(std430, binding = 4) writeonly buffer Visits { uvec4 visit_cells[]; };  // xyz cell, w level
layout(std430, binding = 5) writeonly buffer VisitTs { float visit_ts[]; };
uniform uint visit_capacity;  // visits kept per ray; 0: none
uint visit_ray = 0u;
uint visit_count = 0u;
void record_visit(uint level, uvec3 cell, float t) {
  if (visit_count < visit_capacity) {
    uint at = visit_ray * visit_capacity + visit_count;
    visit_cells[at] = uvec4(cell, level);
    visit_ts[at] = t;
  }
  ++visit_count;
}
#define SVO_VISIT(level, cell, t) record_visit(level, cell, t)

#include "pixel_ray.glsl"
#include "svo_traversal.glsl"

struct TestRay {
  vec4 origin_t_begin;   // xyz origin (normalized object space), w t_begin
  vec4 direction_t_end;  // xyz direction (not normalized), w t_end
};
layout(std430, binding = 0) readonly buffer Rays { TestRay rays[]; };
struct TestHit {
  uint hit;       // 1 or 0
  uint point_id;  // 0xFFFFFFFF on a miss
  float t_hit;
  uint steps;
};
layout(std430, binding = 1) writeonly buffer Hits { TestHit hits[]; };
uniform uint ray_count;

void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i >= ray_count) return;
  visit_ray = i;
  TestRay r = rays[i];
  uint point_id, steps;
  uvec3 cell;
  float t_hit;
  bool hit = svo_first_hit(r.origin_t_begin.xyz, r.direction_t_end.xyz, r.origin_t_begin.w, r.direction_t_end.w,
                           point_id, cell, t_hit, steps);
  hits[i] = TestHit(hit ? 1u : 0u, point_id, t_hit, steps);
}
