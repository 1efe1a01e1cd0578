// First hit of a ray in the sparse voxel octree (runtime/include/vxp/runtime/gpu_svo.h), after Laine &
// Karras 2010, "Efficient Sparse Voxel Octrees": a stack-based descent from the root with PUSH (enter
// an occupied child), ADVANCE (step to the next sibling) and POP (leave the parent), stopping at the
// first occupied leaf. This is the `raytrace` baseline (DESIGN.md, "Baselines").
//
// Include pixel_ray.glsl before this file (for nudge_direction): embedded includes have no guards. An occupied leaf
// is a hit when SVO_ACCEPTS(point, cell, origin, direction) holds (raytrace.comp: the ray meets the voxel's surface,
// surface_slab.glsl, as the SSBVB filter asks); otherwise the walk advances past it.
//
// The walk runs in integer cell coordinates with the ray mirrored so that every direction component is
// positive (L&K's octant mirroring), and every decision compares ray parameters t computed by one
// expression from one integer plane:
//   - a cell is a set of integer coordinates at its level, and a step adds 1 to one coordinate, so the
//     walk is 6-connected (no cell is skipped, ties included) and each step moves the position strictly
//     forward: the loop ends after at most 3 * 2^level steps plus the descents, whatever the rounding;
//   - which child or neighbour the ray is in is decided by t (the child whose entry t <= t_min), never
//     by converting a rounded position to an index, so a position that rounds across a plane cannot put
//     the walk in a cell the t interval disagrees with;
//   - the walk stops when t passes t_end (or the index leaves the root, which is the same plane).
// The mirrored ray has d > 0 on every axis, so along an axis it is in [b, b+1) exactly when
// t_plane(b) <= t < t_plane(b + 1): a ray lying in a plane (d nudged to +-2^-40) belongs to the cells on
// the side it drifts to, which for +-0.0 components is the + side (nudge_direction maps -0.0 to +2^-40).
// Intervals are closed in t, so a cell the ray only touches (at an edge or a vertex where exits tie, or
// a box face it lies in and drifts out of, at t_begin) may be reported: it is entered at that t.

// lod_points cells are 16-bit (GpuSvo::kMaxLevel); the stack holds one node per level.
#define SVO_MAX_LEVEL 16

#ifndef SVO_ACCEPTS
#define SVO_ACCEPTS(point, cell, origin, direction) true
#endif

#include "gpu_contracts.glsl"
layout(std430, binding = BINDING_SVO_NODES) readonly buffer SvoNodes { uvec2 svo_nodes[]; };  // (child_mask, first_child)
uniform uint svo_level;

// The ray in mirrored level-`svo_level` cell units: position p0 + t / inv.
struct SvoRay {
  vec3 p0;
  vec3 inv;
};

// t at which the mirrored ray crosses the integer planes b (level-`svo_level` units). Every caller that
// asks about one plane gets the same float: (b - p0) is exact near the origin, and `precise` keeps the
// compiler from refactoring it into b * inv - p0 * inv, whose rounding would differ between call sites.
vec3 svo_plane_t(SvoRay ray, uvec3 b) {
  precise vec3 t = (vec3(b) - ray.p0) * ray.inv;
  return t;
}

// origin, direction: normalized object space ([-1,1]^3 is the grid), direction not normalized. Returns
// whether the ray, for t in [t_begin, t_end], enters an occupied cell of level `svo_level`; point_id is
// that cell's index in lod_points[svo_level], hit_cell the cell, t_hit the t where it enters it (t_begin for an
// origin inside it), steps the loop iterations (the cost that the paper's Table 2 compares).
bool svo_first_hit(vec3 origin, vec3 direction, float t_begin, float t_end, out uint point_id, out uvec3 hit_cell,
                   out float t_hit, out uint steps) {
  point_id = 0xFFFFFFFFu;
  hit_cell = uvec3(0u);
  t_hit = t_end;
  steps = 0u;

  vec3 d = nudge_direction(direction);
  bvec3 mirrored = lessThan(d, vec3(0.0));
  // Mirroring x -> -x maps the cell i of an axis to 2^level - 1 - i, i.e. child offset c to c ^ mask.
  uint octant_mask = (mirrored.x ? 1u : 0u) | (mirrored.y ? 2u : 0u) | (mirrored.z ? 4u : 0u);
  uint level_count = svo_level;
  float half_cells = float(1u << level_count) * 0.5;  // normalized [-1,1] -> [0, 2^level]
  SvoRay ray;
  ray.p0 = (mix(origin, -origin, mirrored) + 1.0) * half_cells;
  ray.inv = 1.0 / (abs(d) * half_cells);  // finite: |d| >= 2^-40

  // Clip to the root cell with the same plane expression the walk uses, so the walk's last step and the
  // box exit agree to the bit.
  vec3 t_lo = svo_plane_t(ray, uvec3(0u));
  vec3 t_hi = svo_plane_t(ray, uvec3(1u << level_count));
  float t_min = max(max(max(t_lo.x, t_lo.y), t_lo.z), t_begin);
  float t_max = min(min(min(t_hi.x, t_hi.y), t_hi.z), t_end);
  if (!(t_min <= t_max)) return false;  // a miss, an empty range, or NaN from a NaN ray

  uvec2 parent = svo_nodes[0];
  if (level_count == 0u) {  // the root is the leaf: GpuSvo stores its occupancy in node 0
    steps = 1u;
    if (parent.x == 0u) return false;
    point_id = 0u;
    t_hit = t_min;
    return true;
  }
  if (parent.x == 0u) return false;  // empty object

  // stack[l]: the node of level l on the current path (stack[0] the root); the parent of a cell of
  // level l is stack[l - 1]. Indexed by level like L&K's stack by scale, so a POP of several levels is
  // one read.
  uint stack[SVO_MAX_LEVEL];
  stack[0] = 0u;
  uint level = 1u;
  // The child of the root the ray is in at t_min: the upper half on an axis once t has reached its
  // mid-plane.
  uvec3 cell = uvec3(lessThanEqual(svo_plane_t(ray, uvec3(1u << (level_count - 1u))), vec3(t_min)));

  for (;;) {
    ++steps;
#ifdef SVO_VISIT
    // Test hook (svo_traversal_test.comp): every cell the walk looks at, unmirrored, with its entry t.
    SVO_VISIT(level, cell ^ (uvec3(mirrored) * ((1u << level) - 1u)), t_min);
#endif
    uint child = ((cell.x & 1u) | ((cell.y & 1u) << 1) | ((cell.z & 1u) << 2)) ^ octant_mask;
    uint bit = 1u << child;
    if ((parent.x & bit) != 0u) {
      uint index = parent.y + uint(bitCount(parent.x & (bit - 1u)));
      if (level == level_count) {  // the first occupied leaf on the ray that it accepts: done
        uvec3 leaf = cell ^ (uvec3(mirrored) * ((1u << level) - 1u));
        if (SVO_ACCEPTS(index, leaf, origin, d)) {
          point_id = index;
          hit_cell = leaf;
          t_hit = t_min;
          return true;
        }
      } else {
        // PUSH: the ray is inside this occupied cell from t_min on; continue in the child it is in at t_min.
        stack[level] = index;
        parent = svo_nodes[index];
        uvec3 mid = ((cell << 1u) + 1u) << (level_count - level - 1u);
        cell = (cell << 1u) + uvec3(lessThanEqual(svo_plane_t(ray, mid), vec3(t_min)));
        ++level;
        continue;
      }
    }

    // ADVANCE across the cell's nearest exit plane, one axis at a time: where exits tie (the ray leaves
    // through an edge or a corner), stepping x first and then y (at the same t) visits a cell that the
    // ray touches there instead of jumping diagonally past it.
    vec3 t_exit = svo_plane_t(ray, (cell + 1u) << (level_count - level));
    uint axis = (t_exit.x <= t_exit.y && t_exit.x <= t_exit.z) ? 0u : (t_exit.y <= t_exit.z ? 1u : 2u);
    t_min = t_exit[axis];
    if (t_min > t_max) return false;  // past t_end, or out through the root's far face
    uint from = cell[axis];
    // POP: the highest bit the +1 carries into says how many levels up the new cell's parent is.
    uint up = uint(findMSB(from ^ (from + 1u)));
    if (up >= level) return false;  // carried out of the root: left the grid
    cell[axis] = from + 1u;
    if (up > 0u) {
      level -= up;
      cell >>= up;
      parent = svo_nodes[stack[level - 1u]];
    }
  }
  return false;  // not reached
}
