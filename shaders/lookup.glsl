// The lookup table of one level (paper 4.1, 5.1.2; runtime/include/vxp/runtime/gpu_lookup_table.h): cell -> point
// id or LOOKUP_EMPTY, as a rank query over occupancy bits, for both back ends:
//   both:   a page table, a word per page of the level: slot + 1 of a resident page, 0 for an empty (or not
//           resident) page;
//   paged  (default): per slot a record (its first block in the pool, a bit per block of the page) and a pool
//           of the non-empty blocks, 3 words each: a bit per cell and the block's first point;
//   sparse (#define LOOKUP_SPARSE): the blocks as texels of a sparse RGBA32UI 3D texture of the level's blocks,
//           only the driver pages under resident pages committed. The page table is read first, so an
//           uncommitted texel is never fetched and no residency query (GL_EXT_sparse_texture2) is needed.
// A block is 4^3 cells, a Morton run of 64: the id of an occupied cell is the block's first point plus the cells
// set before it in Morton order (the points are stored in Morton order).
#include "gpu_contracts.glsl"

const uint LOOKUP_EMPTY = EMPTY_POINT;

layout(std430, binding = BINDING_LOOKUP_PAGE_TABLE) readonly buffer LookupPageTable { uint lookup_page_table[]; };
#ifdef LOOKUP_SPARSE
layout(binding = UNIT_LOOKUP_BLOCKS) uniform usampler3D lookup_block_texels;
#else
layout(std430, binding = BINDING_LOOKUP_PAGE_RECORDS) readonly buffer LookupPageRecords { uint lookup_page_records[]; };
layout(std430, binding = BINDING_LOOKUP_BLOCKS) readonly buffer LookupBlocks { uint lookup_blocks[]; };
#endif

uniform int lookup_grid_cells;        // cells per axis at this level (2^level)
uniform ivec3 lookup_page_shift;      // log2 of the page size per axis
uniform ivec3 lookup_pages_per_axis;  // pages of the level per axis
uniform int lookup_block_words;       // words of a page record's block bits

// The Morton code of a position with coordinates below 2^10 (x in the lowest bit).
uint lookup_morton(uvec3 p) {
  p = (p | (p << 16)) & 0x030000FFu;
  p = (p | (p << 8)) & 0x0300F00Fu;
  p = (p | (p << 4)) & 0x030C30C3u;
  p = (p | (p << 2)) & 0x09249249u;
  return p.x | (p.y << 1) | (p.z << 2);
}

// Slot + 1 of the page holding `page` (page coordinates), 0 when the page is empty or not resident.
uint lookup_page_slot(ivec3 page) {
  return lookup_page_table[(page.z * lookup_pages_per_axis.y + page.y) * lookup_pages_per_axis.x + page.x];
}

#ifndef LOOKUP_SPARSE
// Which of the 8 blocks of the 8^3 cells around `cell` (a Morton run of 512 cells: an eighth of a 16^3 page) are
// non-empty, from the record of the page of slot + 1 `slot`: 8 bits (0: all empty). Pages of fewer than 8 cells a
// side have no such region (lookup_octants false).
uniform bool lookup_octants;
uint lookup_octant_blocks(uint slot, ivec3 cell) {
  ivec3 local = cell - ((cell >> lookup_page_shift) << lookup_page_shift);
  uint octant = lookup_morton(uvec3(local)) >> 9;
  uint word = lookup_page_records[(slot - 1u) * uint(1 + lookup_block_words) + 1u + (octant >> 2)];
  return (word >> ((octant & 3u) * 8u)) & 0xFFu;
}
#endif

// A block of a resident page: a bit per cell (the cell's Morton code inside the block) and its first point's id;
// cells 0 for an empty block.
struct LookupBlock {
  uvec2 cells;
  uint first_point;
};

// The block holding `cell`, in the page of slot + 1 `slot` (not 0).
LookupBlock lookup_block(uint slot, ivec3 cell) {
#ifdef LOOKUP_SPARSE
  uvec4 texel = texelFetch(lookup_block_texels, cell >> 2, 0);
  return LookupBlock(texel.xy, texel.z);
#else
  ivec3 local = cell - ((cell >> lookup_page_shift) << lookup_page_shift);
  uint block = lookup_morton(uvec3(local)) >> 6;
  uint base = (slot - 1u) * uint(1 + lookup_block_words);
  uint word = lookup_page_records[base + 1u + (block >> 5)];
  uint bit = 1u << (block & 31u);
  if ((word & bit) == 0u) return LookupBlock(uvec2(0u), 0u);
  uint rank = bitCount(word & (bit - 1u));
  for (uint w = 0u; w < (block >> 5); ++w) rank += uint(bitCount(lookup_page_records[base + 1u + w]));
  uint at = (lookup_page_records[base] + rank) * 3u;
  return LookupBlock(uvec2(lookup_blocks[at], lookup_blocks[at + 1u]), lookup_blocks[at + 2u]);
#endif
}

// Whether the 2^3 cells of Morton codes [8 q, 8 q + 8) inside the block (a Morton run of 8) hold any point.
bool lookup_block_octant_empty(LookupBlock b, uint q) { return ((q < 4u ? b.cells.x : b.cells.y) >> ((q & 3u) * 8u) & 0xFFu) == 0u; }

// Whether the cell of Morton code `c` (0..63) inside the block is occupied, and its point id.
bool lookup_block_has(LookupBlock b, uint c) { return ((c < 32u ? b.cells.x >> c : b.cells.y >> (c - 32u)) & 1u) != 0u; }
uint lookup_block_point(LookupBlock b, uint c) {
  uint before = c < 32u ? uint(bitCount(b.cells.x & ((1u << c) - 1u)))
                        : uint(bitCount(b.cells.x)) + uint(bitCount(b.cells.y & ((1u << (c - 32u)) - 1u)));
  return b.first_point + before;
}

// lookup(cell) of DESIGN.md: the point id of a cell of the bound level, or LOOKUP_EMPTY.
uint lookup(ivec3 cell) {
  if (any(lessThan(cell, ivec3(0))) || any(greaterThanEqual(cell, ivec3(lookup_grid_cells)))) return LOOKUP_EMPTY;
  uint slot = lookup_page_slot(cell >> lookup_page_shift);
  if (slot == 0u) return LOOKUP_EMPTY;
  LookupBlock block = lookup_block(slot, cell);
  uint c = lookup_morton(uvec3(cell & 3));
  return lookup_block_has(block, c) ? lookup_block_point(block, c) : LOOKUP_EMPTY;
}
