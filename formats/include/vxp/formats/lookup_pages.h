// The lookup table of one level (paper 4.1, 5.1.2): cell -> point id or kEmptyCell, cut into pages of
// page_size cells. Only non-empty pages are stored, each compressed on its own in the lookup_pages
// section; the page_directory section says where each page's bytes and points are. A runtime reads the
// directory once and then any single page, touching only that page's bytes.
//
// A page's points are one run of the level's Morton order starting at the entry's first_point, so a page
// stores only which of its cells are occupied (an occupancy code, occupancy_code.h): the id of a cell is
// first_point + its rank among the page's occupied cells in Morton order. That is 0.3 bytes a point at
// rest where a table of u32 ids took 3.7; read_page rebuilds the id table.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "vxp/formats/codec.h"
#include "vxp/formats/package_layout.h"

namespace vxp {

class PackageReader;
class PackageWriter;
struct SectionInfo;

inline constexpr std::uint32_t kEmptyCell = 0xFFFFFFFFu;
// page_directory cell_format: a page's bytes are the occupancy code of its cells (SPEC.md).
inline constexpr std::uint32_t kCellFormatOccupancy = 2;

// Whether a page of `size` cells is one run of Morton order: 2^k x 2^k x 2^k, 2^(k+1) x 2^k x 2^k or
// 2^(k+1) x 2^(k+1) x 2^k (each side a power of two up to 256). Only such pages can be stored.
bool is_morton_run_page(const std::array<std::uint32_t, 3>& size);

// Page directory header (32 bytes) and entries (64 bytes each), as on disk (SPEC.md, "page_directory").
struct PageDirectoryHeader {
  std::uint32_t page_size[3];  // cells per page along x, y, z; each a power of two
  std::uint32_t cell_format;   // kCellFormatOccupancy
  std::uint32_t grid_cells;    // cells per axis at this level (2^level)
  std::uint32_t reserved;
  std::uint64_t page_count;
};
static_assert(sizeof(PageDirectoryHeader) == 32);

struct PageEntry {
  std::uint32_t page[3];  // page coordinate (cell / page_size)
  std::uint32_t codec;    // pkg::Codec of this page's bytes: zstd, or none where zstd would not shrink them
  std::uint64_t offset;   // from the start of the lookup_pages section
  std::uint32_t stored_size;
  std::uint32_t raw_size;     // bytes of the page's occupancy code
  std::uint64_t checksum;     // XXH3-64 of the stored bytes
  std::uint64_t first_point;  // the page's points are [first_point, first_point + point_count)
  std::uint32_t point_count;  // non-empty cells in the page
  std::uint32_t reserved0;
  std::uint64_t reserved1;
};
static_assert(sizeof(PageEntry) == 64);

class ZstdContext;

// The stored form of one page: its directory entry (offset not yet set) and bytes.
struct EncodedPage {
  PageEntry entry{};
  std::vector<std::byte> stored;
};
// Encodes one page from the Morton codes of its occupied cells inside the page (strictly increasing, below
// 2^page_bits), whose points are [first_point, first_point + count): the occupancy code, compressed with
// `codec` where that makes it smaller (a page of a few cells is stored as is). Thread-safe with a context per
// thread (null: one made for the call). Throws vxp::Error (usage) for codes out of order or an empty page.
EncodedPage encode_lookup_page(std::array<std::uint32_t, 3> page, std::span<const std::uint64_t> local_codes,
                               unsigned page_bits, std::uint64_t first_point, pkg::Codec codec = pkg::Codec::zstd,
                               int zstd_level = kDefaultZstdLevel, ZstdContext* context = nullptr);
// The same from the page's occupancy code (occupancy_code.h) of `point_count` cells, already encoded.
EncodedPage encode_lookup_page(std::array<std::uint32_t, 3> page, std::span<const std::uint8_t> occupancy,
                               std::uint32_t point_count, std::uint64_t first_point, pkg::Codec codec, int zstd_level,
                               ZstdContext* context);

// Collects the pages of one level and writes its page_directory and lookup_pages sections.
class LookupPagesBuilder {
 public:
  LookupPagesBuilder(std::uint32_t level, std::array<std::uint32_t, 3> page_size, pkg::Codec codec = pkg::Codec::zstd,
                     int zstd_level = kDefaultZstdLevel);
  // `cells` holds page_size x*y*z ids, x fastest; the ids must be first_point + 0 .. point_count - 1 in
  // the Morton order of their cells (the only tables a page can store). An all-empty page is not stored.
  // Throws vxp::Error (usage) for either.
  void add_page(std::array<std::uint32_t, 3> page, std::span<const std::uint32_t> cells, std::uint64_t first_point,
                std::uint32_t point_count);
  // A page encoded by encode_lookup_page (pages made in parallel, then added in any order).
  void add_encoded_page(EncodedPage page);
  std::size_t page_count() const { return entries_.size(); }
  // Sorts the directory by Morton code of the page coordinate and appends both sections.
  void write(PackageWriter& writer);

 private:
  std::uint32_t level_;
  std::array<std::uint32_t, 3> page_size_;
  pkg::Codec codec_;
  int zstd_level_;
  unsigned page_bits_;
  std::vector<PageEntry> entries_;
  std::vector<std::byte> bytes_;
};

// The lookup table of one level as a reader sees it: the verified directory, and pages read on demand.
class LookupPages {
 public:
  // Reads and checks the page directory of `level` (checksum, header, every entry against the
  // lookup_pages section). Throws vxp::Error (bad_input) naming the file, section and entry.
  // The reader must outlive this object (pages are read through it).
  LookupPages(const PackageReader& reader, std::uint32_t level);
  LookupPages(const PackageReader&& reader, std::uint32_t level) = delete;

  const PageDirectoryHeader& header() const { return header_; }
  const std::vector<PageEntry>& entries() const { return entries_; }
  // The entry of a page coordinate, or nullptr if that page is empty.
  const PageEntry* find(std::array<std::uint32_t, 3> page) const;
  // The cells of one page (page_size x*y*z ids, x fastest, kEmptyCell where empty), rebuilt from its
  // occupancy code; verifies that page's checksum only. Throws vxp::Error (bad_input) naming the section
  // and page when the bytes do not decode or hold other than point_count cells.
  std::vector<std::uint32_t> read_page(const PageEntry& entry) const;
  // The page's occupied cells as Morton codes inside the page (the low bits of their codes in the level), in
  // increasing order: the k-th holds point first_point + k. Checks as read_page does.
  std::vector<std::uint64_t> read_page_codes(const PageEntry& entry) const;

 private:
  const PackageReader& reader_;
  const SectionInfo* pages_section_;
  std::uint32_t level_;
  PageDirectoryHeader header_{};
  std::vector<PageEntry> entries_;  // Morton order of page coordinate
  std::vector<std::uint64_t> keys_;
  unsigned page_bits_ = 0;  // bits of a cell's Morton code inside a page
};

}  // namespace vxp
