// The filter's ray march (paper 4.2, 5.1.3): an exact 3D DDA through the lookup table of one level, in the
// object's normalized space, that leaves the largest empty box around the current cell in one step (a page, an
// 8^3 region of one, a 4^3 block or a 2^3 part of one: the hierarchy a mip-mapped table would give, read from the
// bits the table holds anyway) and reads a cell's id from the same bits that say it is occupied (lookup.glsl).
//
// Every step recomputes the crossing t of the current box's faces from integer coordinates (no accumulated
// tMax), so rounding never drifts; the cell after a box is set explicitly on the axes whose face the ray leaves
// through and clamped into the box on the others, so no cell is skipped or visited twice and the march always
// moves forward. It terminates on t (and on leaving the grid), never on a count of cells. Direction components
// are nudged away from zero first (pixel_ray.glsl).
//
// An occupied cell is a hit when LOOKUP_MARCH_ACCEPTS(point, cell, origin, direction) holds (the filter defines
// it as "the ray meets the voxel's surface", surface_slab.glsl); otherwise the march goes on past it.
#include "lookup.glsl"

#ifndef LOOKUP_MARCH_ACCEPTS
#define LOOKUP_MARCH_ACCEPTS(point, cell, origin, direction) true
#endif

struct MarchHit {
  uint point;  // LOOKUP_EMPTY when the ray leaves [t_begin, t_end] without a hit
  ivec3 cell;  // the hit cell
  float t;     // where the ray enters the hit cell (or t_begin when it starts inside it)
  uint steps;  // boxes visited: cells, blocks and pages
};

// Moves `cell` to the cell the ray enters when it leaves the box [lo, lo + size) at the box's exit t.
void march_leave_box(vec3 P, vec3 D, vec3 inv_D, ivec3 lo, ivec3 size, inout ivec3 cell, inout float t) {
  ivec3 hi = lo + size;
  bvec3 forward = greaterThan(D, vec3(0.0));
  vec3 face = vec3(mix(lo, hi, forward));
  vec3 t_face = (face - P) * inv_D;
  float t_exit = min(min(t_face.x, t_face.y), t_face.z);
  // Axes whose face is crossed at t_exit step out of the box together (a ray through an edge or corner
  // moves diagonally: the cells it would only touch at that edge have no volume on it).
  bvec3 exits = lessThanEqual(t_face, vec3(t_exit));
  ivec3 beyond = mix(lo - 1, hi, forward);
  ivec3 inside = clamp(ivec3(floor(P + D * t_exit)), lo, hi - 1);
  cell = mix(inside, beyond, exits);
  t = max(t, t_exit);
}

MarchHit march_lookup(vec3 origin, vec3 direction, float t_begin, float t_end) {
  float cells = float(lookup_grid_cells);
  // Level cell coordinates: [-1,1] -> [0, cells]; the same t parametrizes both.
  vec3 P = (origin + 1.0) * (0.5 * cells);
  vec3 D = nudge_direction(direction) * (0.5 * cells);
  vec3 inv_D = 1.0 / D;
  ivec3 page_size = ivec3(1) << lookup_page_shift;

  MarchHit hit = MarchHit(LOOKUP_EMPTY, ivec3(0), t_begin, 0u);
  float t = t_begin;
  ivec3 cell = clamp(ivec3(floor(P + D * t)), ivec3(0), ivec3(lookup_grid_cells - 1));
  // The page, region and block of the last step: consecutive cells mostly share them, so their reads are reused.
  ivec3 page = ivec3(-1), octant = ivec3(-1), block = ivec3(-1);
  uint slot = 0u, octant_blocks = 0xFFu;
  LookupBlock bits = LookupBlock(uvec2(0u), 0u);
  // Every box left moves at least one axis one cell forward: 3 * cells steps bound any ray.
  uint max_steps = uint(3 * lookup_grid_cells + 3);
  while (hit.steps < max_steps) {
    if (t > t_end || any(lessThan(cell, ivec3(0))) || any(greaterThanEqual(cell, ivec3(lookup_grid_cells)))) break;
    ++hit.steps;
    ivec3 cell_page = cell >> lookup_page_shift;
    if (cell_page != page) {
      page = cell_page;
      slot = lookup_page_slot(page);
      octant = block = ivec3(-1);
    }
    if (slot == 0u) {
      march_leave_box(P, D, inv_D, page << lookup_page_shift, page_size, cell, t);
      continue;
    }
#ifndef LOOKUP_SPARSE
    if (lookup_octants) {
      ivec3 cell_octant = cell >> 3;
      if (cell_octant != octant) {
        octant = cell_octant;
        octant_blocks = lookup_octant_blocks(slot, cell);
      }
      if (octant_blocks == 0u) {
        march_leave_box(P, D, inv_D, octant << 3, ivec3(8), cell, t);
        continue;
      }
    }
#endif
    ivec3 cell_block = cell >> 2;
    if (cell_block != block) {
      block = cell_block;
      bits = lookup_block(slot, cell);
    }
    if (bits.cells == uvec2(0u)) {
      march_leave_box(P, D, inv_D, block << 2, ivec3(4), cell, t);
      continue;
    }
    uint c = lookup_morton(uvec3(cell & 3));
    if (lookup_block_octant_empty(bits, c >> 3)) {
      march_leave_box(P, D, inv_D, (cell >> 1) << 1, ivec3(2), cell, t);
      continue;
    }
    if (lookup_block_has(bits, c)) {
      uint point = lookup_block_point(bits, c);
      if (LOOKUP_MARCH_ACCEPTS(point, cell, origin, direction)) {
        hit.point = point;
        hit.cell = cell;
        hit.t = t;
        break;
      }
    }
    march_leave_box(P, D, inv_D, cell, ivec3(1), cell, t);
  }
  if (hit.point != LOOKUP_EMPTY && hit.t > t_end) hit.point = LOOKUP_EMPTY;
  return hit;
}
