#include "vxp/formats/coarse_occupancy.h"

#include <algorithm>
#include <bit>
#include <cstring>

#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"

namespace vxp {

namespace {

struct Header {
  std::uint32_t block_size;
  std::uint32_t words_per_page;
  std::uint64_t page_count;
};
static_assert(sizeof(Header) == 16);

}  // namespace

CoarseOccupancyLayout CoarseOccupancyLayout::of(const std::array<std::uint32_t, 3>& page_size,
                                                std::uint32_t block_size) {
  if (block_size == 0 || !std::has_single_bit(block_size))
    throw Error(ErrorKind::usage, "block size " + std::to_string(block_size) + " is not a power of two");
  CoarseOccupancyLayout layout;
  layout.block_size = block_size;
  for (int a = 0; a < 3; ++a) {
    if (page_size[a] == 0) throw Error(ErrorKind::usage, "coarse occupancy of a page with a side of 0");
    layout.blocks[a] = std::max(1u, page_size[a] / block_size);
  }
  layout.words_per_page = (layout.block_count() + 63) / 64;
  return layout;
}

std::vector<std::byte> encode_coarse_occupancy(const CoarseOccupancyLayout& layout,
                                               std::span<const std::uint64_t> words) {
  if (words.size() % layout.words_per_page != 0)
    throw Error(ErrorKind::usage, "coarse occupancy: " + std::to_string(words.size()) + " words are not pages of " +
                                      std::to_string(layout.words_per_page));
  const Header header{layout.block_size, layout.words_per_page, words.size() / layout.words_per_page};
  std::vector<std::byte> raw(sizeof header + words.size_bytes());
  std::memcpy(raw.data(), &header, sizeof header);
  if (!words.empty()) std::memcpy(raw.data() + sizeof header, words.data(), words.size_bytes());
  return raw;
}

CoarseOccupancy decode_coarse_occupancy(std::span<const std::byte> raw, const std::array<std::uint32_t, 3>& page_size,
                                        std::uint64_t page_count, const std::string& where) {
  Header header{};
  if (raw.size() >= sizeof header) std::memcpy(&header, raw.data(), sizeof header);
  if (raw.size() < sizeof header || header.block_size == 0 || !std::has_single_bit(header.block_size) ||
      header.page_count != page_count)
    throw Error(ErrorKind::bad_input, where + ": header does not match the page directory");
  CoarseOccupancy out;
  out.layout = CoarseOccupancyLayout::of(page_size, header.block_size);
  out.page_count = page_count;
  const std::uint64_t words = out.layout.words_per_page;
  // page_count is the directory's, already bounded by its section size; the product cannot overflow.
  if (header.words_per_page != words || (raw.size() - sizeof header) / 8 != page_count * words ||
      (raw.size() - sizeof header) % 8 != 0)
    throw Error(ErrorKind::bad_input, where + ": size does not match " + std::to_string(page_count) + " pages of " +
                                          std::to_string(words) + " words");
  out.words.resize(page_count * words);
  if (!out.words.empty()) std::memcpy(out.words.data(), raw.data() + sizeof header, out.words.size() * 8);
  return out;
}

std::vector<std::uint64_t> coarse_occupancy_of_cells(const CoarseOccupancyLayout& layout,
                                                     const std::array<std::uint32_t, 3>& size,
                                                     std::span<const std::uint32_t> cells) {
  std::vector<std::uint64_t> words(layout.words_per_page, 0);
  for (std::uint32_t z = 0; z < size[2]; ++z)
    for (std::uint32_t y = 0; y < size[1]; ++y)
      for (std::uint32_t x = 0; x < size[0]; ++x)
        if (cells[(std::size_t(z) * size[1] + y) * size[0] + x] != kEmptyCell) layout.mark(words.data(), x, y, z);
  return words;
}

}  // namespace vxp
