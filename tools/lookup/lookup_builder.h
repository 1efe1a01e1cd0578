// The bake-lookup stage's builder: the paged lookup table of one level (paper 4.1, 5.1.2; SPEC.md
// "page_directory", "lookup_pages", "coarse_occupancy") from the level's cells given one after another in
// Morton order, the order of lod_points, so that a cell's point id is its rank. A page is a Morton run of
// cells (page shapes n^3, 2n x n^2, 2n x 2n x n), so each page closes when the run does: the builder keeps one
// open page, stores each closed page's occupancy code (about a third of a byte a cell) and block bits, and
// compresses the pages in parallel when the level is written. Deterministic: each page is compressed alone.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "vxp/formats/coarse_occupancy.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/occupancy_code.h"
#include "vxp/formats/package_layout.h"

namespace vxp {

class PackageWriter;

struct LookupOptions {
  std::array<std::uint32_t, 3> page_size{16, 16, 16};
  std::uint32_t block_size = 4;  // coarse occupancy: one bit per block^3 cells of a page
  pkg::Codec codec = pkg::Codec::zstd;
};

// Throws vxp::Error (usage) for a page size that is not a power of two up to 256 per side or not one Morton
// run, or a block size that is not a power of two.
void check_lookup_options(const LookupOptions& options);

class LookupLevelBuilder {
 public:
  // Pages never exceed the level's grid: coarse levels get one page of the whole grid. Throws as
  // check_lookup_options does.
  LookupLevelBuilder(std::uint32_t level, const LookupOptions& options);
  // The next cell of the level (its Morton code at the level). Throws vxp::Error (bad_input) when it is not
  // after the previous one.
  void append(std::uint64_t code);
  void append(std::span<const std::uint64_t> codes) {
    for (const std::uint64_t code : codes) append(code);
  }
  std::uint64_t cell_count() const { return cells_; }
  // Compresses the pages (in parallel on TBB's threads); write() does it if this was not called.
  void encode();
  // Appends page_directory, lookup_pages and coarse_occupancy.
  void write(PackageWriter& writer);

 private:
  void close_page();

  std::uint32_t level_;
  LookupOptions options_;
  std::array<std::uint32_t, 3> size_;
  unsigned page_bits_ = 0;
  unsigned shift_[3] = {0, 0, 0};
  CoarseOccupancyLayout layout_;
  std::uint64_t cells_ = 0;
  std::uint64_t last_ = 0;
  // The open page: its run (code >> page_bits), first point and cells' codes inside it.
  std::uint64_t run_ = 0;
  std::uint64_t first_ = 0;
  std::vector<std::uint64_t> open_;
  // Closed pages: their occupancy codes back to back, and where each is.
  struct Closed {
    std::array<std::uint32_t, 3> page;
    std::uint64_t first_point;
    std::uint32_t point_count;
    std::uint64_t code_offset, code_size;
    std::uint64_t words_offset;
  };
  std::vector<Closed> closed_;
  std::vector<std::uint8_t> codes_;
  std::vector<std::uint64_t> words_;
  OccupancyEncoder encoder_;
  // The block bit of each cell by its code inside the page, for pages of up to 2^16 cells (else computed).
  std::vector<std::uint16_t> block_of_;
  bool encoded_ = false;
  std::vector<EncodedPage> pages_;
};

// Bakes the lookup table of one level from its point records (Morton order) and appends its sections.
// Throws vxp::Error: usage as check_lookup_options, bad_input for records out of Morton order.
void write_lookup_level(PackageWriter& writer, std::uint32_t level, std::span<const PointRecord> points,
                        const LookupOptions& options);

}  // namespace vxp
