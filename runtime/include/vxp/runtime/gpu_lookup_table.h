// The lookup table of one level on the GPU (paper 4.1, 5.1.2; DESIGN.md "Lookup tables on the GPU"): cell -> point
// id or EMPTY, behind one C++ interface and one shader interface (shaders/lookup.glsl), in memory that follows the
// voxels rather than the pages.
//
// A package page (P cells a side, a Morton run of the level's points, SPEC.md) is cut into blocks of 4^3 cells,
// themselves Morton runs of 64 (a page of a level smaller than that is one block). A block holds a bit per cell (in
// Morton order inside the block) and the id of its first point; the id of an occupied cell is that plus the number of
// occupied cells before it in the block (a rank query: one popcount), because points are stored in Morton order. The
// march tests the same bits it would read for an id, so the id costs nothing more than finding the hit.
//   page table (both back ends): a word per page of the level: slot + 1 of a resident page, 0 for an empty one or
//       one not resident, so the march skips an empty page in one step;
//   paged:  per resident page a record (its first block in the pool, a bit per block: which are non-empty) and the
//       pool of its non-empty blocks (12 bytes each), so a block is found by a second rank query, and only
//       non-empty blocks take memory (about 0.6 bytes a voxel at level 11 on the Bunny, against 16 KiB a page
//       for the dense 32-bit ids this replaced);
//   sparse: the blocks as one sparse RGBA32UI 3D texture of the level's blocks (GL_ARB_sparse_texture), only the
//       driver pages under resident package pages committed (sparse_commit_plan.h), so a block is one texel
//       fetch; a level smaller than a driver page is a small dense texture.
// A table holds all of its level's pages or, streamed (LevelStreamer), any subset of them: a page not resident
// reads as empty, so the march must only be run where every page it can reach is resident (the streamer's rule).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "vxp/formats/lookup_pages.h"

namespace vxp {

class PackageReader;
class ShaderProgram;
class SparseCommitPlan;

enum class LookupBackend { automatic, sparse, paged };
const char* to_string(LookupBackend backend);
// "auto", "sparse" or "paged"; throws vxp::Error (usage) naming the text otherwise.
LookupBackend parse_lookup_backend(const std::string& text);
// What `automatic` is on this context: paged, until the sparse back end has passed the GL suites on a GPU
// (scripts/gpu-bundle); needs a current context.
LookupBackend resolved_backend(LookupBackend backend);

// One page's occupied cells as the GPU holds them: its non-empty blocks in Morton order, each with a bit per cell
// (bit = the cell's Morton code inside the block) and its first point's id.
struct DecodedPage {
  std::vector<std::uint32_t> block_bits;   // a bit per block of the page (blocks / 32 words, at least 1)
  std::vector<std::uint64_t> block_cells;  // per non-empty block
  std::vector<std::uint32_t> block_first;  // per non-empty block
};

// The page directory of a level and the pages read and decoded so far (each page's checksum verified): CPU work
// only, so a streaming runtime does it off the render thread. Throws vxp::Error (bad_input) for a missing or
// damaged section.
struct DecodedLookup {
  std::uint32_t level = 0;
  std::string path;  // the package, for messages
  PageDirectoryHeader header{};
  std::vector<PageEntry> entries;
  std::vector<DecodedPage> pages;  // in entry order; empty for a directory read alone
};
DecodedLookup decode_lookup(const PackageReader& reader, std::uint32_t level);
// The directory only: what a streamed table starts from.
DecodedLookup decode_lookup_directory(const PackageReader& reader, std::uint32_t level);
// The page `entry` of a level with pages of `header`, from its cells' Morton codes inside the page
// (LookupPages::read_page_codes).
DecodedPage decode_page(const PageDirectoryHeader& header, const PageEntry& entry,
                        std::span<const std::uint64_t> codes);

class GpuLookupTable {
 public:
  // Uploads a decoded level with every page; `automatic` is resolved_backend's. Needs a current GL 4.5 context.
  // Throws vxp::Error (environment) when the driver cannot hold the table (sparse asked for without the extension,
  // a texture larger than the driver allows).
  GpuLookupTable(const DecodedLookup& decoded, LookupBackend backend);
  // decode_lookup, then upload.
  GpuLookupTable(const PackageReader& reader, std::uint32_t level, LookupBackend backend)
      : GpuLookupTable(decode_lookup(reader, level), backend) {}
  // A table of the level `directory` describes with no page resident; pages come with update_pages.
  static std::unique_ptr<GpuLookupTable> without_pages(const DecodedLookup& directory, LookupBackend backend);
  // What the paged back end holds, in bytes: the level with no page resident, and what one page adds (its record
  // and blocks). A streaming budget plans with these; the sparse back end commits driver pages instead, which it
  // reports in gpu_bytes().
  static std::uint64_t base_gpu_bytes(const DecodedLookup& directory);
  static std::uint64_t page_gpu_bytes(const DecodedLookup& directory, const DecodedPage& page);
  ~GpuLookupTable();
  GpuLookupTable(const GpuLookupTable&) = delete;
  GpuLookupTable& operator=(const GpuLookupTable&) = delete;

  LookupBackend backend() const { return backend_; }
  std::uint32_t level() const { return level_; }
  // The #defines a program that includes lookup.glsl must be built with for this back end.
  std::vector<std::string> shader_defines() const;
  // Binds the buffers and textures of lookup.glsl and sets its uniforms on `program` (which must be in use).
  void bind(const ShaderProgram& program) const;

  // Evicts the pages `evict`, then uploads the pages `upload` (indices into the directory's entries, with their
  // decoded pages in `pages`, in that order). An index already resident (upload) or not resident (evict) is
  // skipped. Throws vxp::Error (usage) for an index past the directory or a count that does not match.
  void update_pages(std::span<const std::uint32_t> evict, std::span<const std::uint32_t> upload,
                    std::span<const DecodedPage> pages);
  bool page_resident(std::uint32_t entry) const { return slot_of_entry_.at(entry) != 0; }
  std::uint64_t page_count() const { return pages_.size(); }        // stored pages of the level
  std::uint64_t pages_resident() const { return pages_resident_; }  // of which on the GPU
  std::uint64_t gpu_bytes() const { return gpu_bytes_; }            // buffers and textures, as allocated
  std::uint64_t blocks_resident() const { return blocks_resident_; }
  // Sparse only: the driver's page size for the block texture, and the driver pages committed.
  std::uint32_t driver_page_size(int axis) const { return driver_page_[axis]; }
  std::uint64_t driver_pages_committed() const;

  // The ids of `cells` (x, y, z each) read by lookup.glsl's lookup() on the GPU (tests and tools; synchronizes).
  std::vector<std::uint32_t> read_cells(std::span<const std::array<std::uint32_t, 3>> cells) const;
  std::uint32_t read_cell(std::uint32_t x, std::uint32_t y, std::uint32_t z) const;

 private:
  GpuLookupTable(const DecodedLookup& directory, LookupBackend backend, bool upload_all);
  void write_paged_pool();
  void write_sparse_page(std::uint32_t entry, const DecodedPage* page);
  std::uint64_t allocated_bytes() const;

  LookupBackend backend_;
  std::uint32_t level_;
  std::string path_;
  std::uint32_t grid_cells_ = 0;
  std::uint32_t page_[3] = {};
  std::uint32_t page_shift_[3] = {};
  std::uint32_t pages_per_axis_[3] = {};
  std::uint32_t blocks_per_page_ = 0;
  std::uint32_t block_words_ = 0;  // words of a page's block bits
  std::uint32_t driver_page_[3] = {};
  std::vector<std::array<std::uint32_t, 3>> pages_;  // page coordinate of each directory entry
  std::vector<std::uint32_t> slot_of_entry_;         // slot + 1 of each entry, 0 while not resident
  std::vector<std::uint32_t> entry_of_slot_;         // UINT32_MAX for a free slot
  std::vector<DecodedPage> resident_;                // paged: each slot's page (the pool is rebuilt from them)
  std::uint64_t pages_resident_ = 0;
  std::uint64_t blocks_resident_ = 0;
  std::unique_ptr<SparseCommitPlan> commits_;  // sparse with a level of whole driver pages
  std::uint64_t gpu_bytes_ = 0;
  std::uint64_t pool_bytes_ = 0;  // paged: the page records and blocks as allocated
  unsigned page_table_ = 0;       // buffer: a word per page
  unsigned page_records_ = 0;     // paged: buffer, per slot its first block and block bits
  unsigned blocks_ = 0;           // paged: buffer, 3 words per block; sparse: the RGBA32UI block texture
};

}  // namespace vxp
