// The lookup table of one level (paper 4.1, 5.1.2): cell -> point id or LOOKUP_EMPTY, behind one interface
// for both back ends (runtime/include/vxp/runtime/gpu_lookup_table.h):
//   paged  (default): a page table (one texel per page: brick-pool slot + 1, or 0 for an empty page) and
//          a 3D brick pool holding the non-empty pages side by side;
//   sparse (#define LOOKUP_SPARSE): the page table as above for skipping, and the level's whole table as
//          one sparse texture with only the non-empty pages committed. The march never fetches a texel of
//          an empty page (the page table says it is empty first), so uncommitted texels are never read
//          and no residency query (GL_EXT_sparse_texture2) is needed.
// Both keep, per non-empty page, a bit per block of cells (coarse_occupancy) so the march also skips the
// empty blocks inside a page, and a bit per cell, so it reads the id texture only for the cell it hits: on
// llvmpipe a 3D texel fetch costs several times a buffer read, and the march tests many empty cells.

#include "gpu_contracts.glsl"
const uint LOOKUP_EMPTY = EMPTY_POINT;

layout(binding = UNIT_LOOKUP_PAGE_TABLE) uniform usampler3D lookup_page_table;
layout(binding = UNIT_LOOKUP_CELLS) uniform usampler3D lookup_cells;  // paged: the brick pool; sparse: the whole table
layout(std430, binding = BINDING_LOOKUP_OCCUPANCY) readonly buffer LookupOccupancy { uint lookup_occupancy[]; };

uniform int lookup_grid_cells;          // cells per axis at this level (2^level)
uniform ivec3 lookup_page_shift;        // log2 of the page size per axis
uniform ivec3 lookup_block_shift;       // log2 of the block size per axis (at most the page size)
uniform ivec3 lookup_blocks_per_page;   // page size / block size per axis
uniform int lookup_words_per_page;      // 32-bit occupancy words per page: block bits, then cell bits
uniform int lookup_block_words;         // of which the block bits take this many
uniform ivec2 lookup_pool_bricks;       // paged: bricks per pool row (x) and per pool layer (x * y)

// Slot + 1 of the page holding `page` (page coordinates), 0 when the page is empty (not stored).
uint lookup_page_slot(ivec3 page) { return texelFetch(lookup_page_table, page, 0).r; }

bool lookup_block_occupied(uint slot, ivec3 block) {
  int bit = (block.z * lookup_blocks_per_page.y + block.y) * lookup_blocks_per_page.x + block.x;
  uint word = lookup_occupancy[int(slot) * lookup_words_per_page + (bit >> 5)];
  return (word & (1u << uint(bit & 31))) != 0u;
}

// Whether the cell at `local` (inside its page) holds a point; the cells numbered x fastest, as in the page.
bool lookup_cell_occupied(uint slot, ivec3 local) {
  ivec3 size = ivec3(1) << lookup_page_shift;
  int bit = (local.z * size.y + local.y) * size.x + local.x;
  uint word = lookup_occupancy[int(slot) * lookup_words_per_page + lookup_block_words + (bit >> 5)];
  return (word & (1u << uint(bit & 31))) != 0u;
}

// The id in a stored page; `local` is the cell's position inside its page.
uint lookup_stored_cell(uint slot, ivec3 cell, ivec3 local) {
#ifdef LOOKUP_SPARSE
  return texelFetch(lookup_cells, cell, 0).r;
#else
  int s = int(slot);
  ivec3 brick = ivec3(s % lookup_pool_bricks.x, (s / lookup_pool_bricks.x) % lookup_pool_bricks.y,
                      s / (lookup_pool_bricks.x * lookup_pool_bricks.y));
  return texelFetch(lookup_cells, (brick << lookup_page_shift) + local, 0).r;
#endif
}

// lookup(cell) of DESIGN.md: the point id of a cell of the bound level, or LOOKUP_EMPTY.
uint lookup(ivec3 cell) {
  if (any(lessThan(cell, ivec3(0))) || any(greaterThanEqual(cell, ivec3(lookup_grid_cells)))) return LOOKUP_EMPTY;
  ivec3 page = cell >> lookup_page_shift;
  uint slot = lookup_page_slot(page);
  if (slot == 0u) return LOOKUP_EMPTY;
  return lookup_stored_cell(slot - 1u, cell, cell - (page << lookup_page_shift));
}
