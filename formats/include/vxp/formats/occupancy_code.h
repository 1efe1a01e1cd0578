// The occupancy code (SPEC.md, "Occupancy code"): a set of cells given as their Morton codes, stored as the
// child masks of the octree above them, breadth first. Surface voxels cost about 3 bits a cell this way
// (one mask byte per 2x2x2 parent, fewer above), against 8 bits a cell for a plain bit mask of a 16^3
// page and 32 bits for a table of point ids; the masks then compress further with zstd.
//
// Both lod_points (the cells of a whole level) and each lookup page (the cells of one Morton run) store
// their cells this way, so one decoder serves both. The decoder is safe on untrusted input.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "vxp/formats/byte_buffer.h"

namespace vxp {

// The same code built one cell at a time, for cells that arrive in Morton order (a level streamed tile by
// tile): each depth keeps its masks apart, and a cell touches only the depths where its prefix is new
// (amortized one mask update per cell). Memory: the masks, about a third of a byte per cell on a surface.
class OccupancyEncoder {
 public:
  // Throws vxp::Error (usage) for bits > 63.
  explicit OccupancyEncoder(unsigned bits);
  // `code` below 2^bits, greater than every code before it. Throws vxp::Error (usage) otherwise.
  void append(std::uint64_t code);
  std::uint64_t count() const { return count_; }
  // Bytes of the code so far.
  std::uint64_t size() const;
  // Appends the code (the depths in order) to `out`.
  void write_to(std::vector<std::uint8_t>& out) const;
  // The depths' masks in order: concatenated they are the code.
  const std::vector<ByteBuffer>& depths() const { return masks_; }
  // Empties the code, keeping its memory (one encoder for many small codes).
  void clear();

 private:
  unsigned bits_;
  unsigned top_;
  std::uint64_t count_ = 0;
  std::uint64_t last_ = 0;
  std::vector<ByteBuffer> masks_;  // per depth
};

// Encodes `codes`, strictly increasing Morton codes below 2^bits (bits <= 63), as the occupancy code of a
// tree of ceil(bits / 3) levels of masks: the top mask covers the highest (bits - 3 (depth - 1)) bits, so
// for bits = 3k + 1 or 3k + 2 it has 2 or 4 children. Throws vxp::Error (usage) for codes out of order or
// range. An empty set encodes to no bytes; bits = 0 (a single cell) encodes to no bytes as well.
std::vector<std::uint8_t> encode_occupancy(std::span<const std::uint64_t> codes, unsigned bits);

// The largest number of bytes a valid code of `cells` (= 2^bits) possible cells can take: no more
// masks than cells. For bounds checks before anything is allocated.
inline std::uint64_t max_occupancy_code_bytes(std::uint64_t cells) { return cells; }

// Decodes an occupancy code of `bits`-bit Morton codes into the codes, in increasing order. `expected`
// is the number of cells the caller's directory records; `where` names the section and item in messages.
// Throws vxp::Error (bad_input) when the bytes end early or are left over, a mask is zero, a top mask
// names children that do not exist, or the code holds other than `expected` cells (expected 0 with bits
// > 0 means no bytes; bits = 0 means exactly one cell and no bytes).
std::vector<std::uint64_t> decode_occupancy(std::span<const std::uint8_t> bytes, unsigned bits, std::uint64_t expected,
                                            const std::string& where);

}  // namespace vxp
