// The coarse_occupancy section of a level (SPEC.md, "coarse_occupancy"): for each stored lookup page, in
// directory order, one bit per block of block_size^3 cells, set where the block holds a point, so that a
// march skips empty blocks inside a page. One block-index formula for every reader and writer:
// CoarseOccupancyLayout::block_index (the runtime's GPU upload computes the same bits and should call it).
// The decoder is safe on untrusted input.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vxp {

class PackageReader;

struct CoarseOccupancyLayout {
  std::array<std::uint32_t, 3> blocks{1, 1, 1};  // per axis: max(1, page side / block_size)
  std::uint32_t block_size = 4;                  // cells per block edge, a power of two
  std::uint32_t words_per_page = 1;              // u64 words of block bits per page

  // Throws vxp::Error (usage) for a block size that is not a power of two or a page side that is zero.
  static CoarseOccupancyLayout of(const std::array<std::uint32_t, 3>& page_size, std::uint32_t block_size);
  std::uint32_t block_count() const { return blocks[0] * blocks[1] * blocks[2]; }
  // The bit of the block that holds cell (x, y, z) of a page (coordinates inside the page), x fastest:
  // (bz * ny + by) * nx + bx with b = cell / block_size.
  std::uint32_t block_index(std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    return ((z / block_size) * blocks[1] + y / block_size) * blocks[0] + x / block_size;
  }
  // Sets the bit of cell (x, y, z) in a page's words.
  void mark(std::uint64_t* page_words, std::uint32_t x, std::uint32_t y, std::uint32_t z) const {
    const std::uint32_t b = block_index(x, y, z);
    page_words[b / 64] |= std::uint64_t(1) << (b % 64);
  }
};

// The section's raw bytes: the 16-byte header, then words_per_page words for each page (`words`, directory
// order, page_count x words_per_page long). Throws vxp::Error (usage) when `words` is not whole pages.
std::vector<std::byte> encode_coarse_occupancy(const CoarseOccupancyLayout& layout,
                                               std::span<const std::uint64_t> words);

struct CoarseOccupancy {
  CoarseOccupancyLayout layout;
  std::uint64_t page_count = 0;
  std::vector<std::uint64_t> words;  // page_count x words_per_page
  std::span<const std::uint64_t> page(std::size_t i) const {
    return std::span(words).subspan(i * layout.words_per_page, layout.words_per_page);
  }
};

// Decodes raw coarse_occupancy bytes for pages of `page_size` and the directory's `page_count`. Throws
// vxp::Error (bad_input) naming `where` when the header or the size disagrees with them.
CoarseOccupancy decode_coarse_occupancy(std::span<const std::byte> raw, const std::array<std::uint32_t, 3>& page_size,
                                        std::uint64_t page_count, const std::string& where);

// The block bits of one page from its cell table (page_size x*y*z ids, x fastest, kEmptyCell where empty).
std::vector<std::uint64_t> coarse_occupancy_of_cells(const CoarseOccupancyLayout& layout,
                                                     const std::array<std::uint32_t, 3>& page_size,
                                                     std::span<const std::uint32_t> cells);

}  // namespace vxp
