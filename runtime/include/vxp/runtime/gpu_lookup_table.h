// The lookup table of one level on the GPU (paper 4.1, 5.1.2; DESIGN.md "Lookup tables on the GPU"), behind
// one C++ interface and one shader interface (shaders/lookup.glsl) for both back ends:
//   sparse: an R32UI 3D texture of the whole level with GL_ARB_sparse_texture, committing only the driver
//           pages (of the size the driver reports) that hold a non-empty package page;
//   paged:  a page table (a texel per page: brick-pool slot + 1, or 0) and a 3D brick pool of the stored
//           pages; the only back end on drivers without sparse textures (Mesa's llvmpipe).
// Both also get a page table for skipping empty pages, a bit per block of 4^3 cells of each stored page for
// skipping empty blocks and a bit per cell (1/32 of the ids' memory) so that the march fetches an id only
// where it hits; both upload only the stored (non-empty) pages.
//
// A table holds all of its level's stored pages or, streamed (LevelStreamer), any subset of them: a page not
// resident reads as empty in the page table, so the march must only be run where every page it can reach is
// resident (the streamer's rule). Pages come and go in batches (update_pages); after each batch the brick pool
// and the occupancy buffer are the box of bricks the pool would have for that many pages, so the bytes held are
// the bytes planned_gpu_bytes says; a batch that leaves the box as it was copies nothing.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <tuple>
#include <vector>

#include "vxp/formats/lookup_pages.h"

namespace vxp {

class PackageReader;
class ShaderProgram;

enum class LookupBackend { automatic, sparse, paged };
const char* to_string(LookupBackend backend);
// "auto", "sparse" or "paged"; throws vxp::Error (usage) otherwise.
LookupBackend parse_lookup_backend(const std::string& text);

// The page directory and every stored page of a level, read and decoded (each page's checksum verified):
// CPU work only, so a streaming runtime does it off the render thread. Throws vxp::Error (bad_input) for a
// missing or damaged section.
struct DecodedLookup {
  std::uint32_t level = 0;
  std::string path;  // the package, for messages
  PageDirectoryHeader header{};
  std::vector<PageEntry> entries;
  std::vector<std::uint32_t> cells;  // the pages' cells in entry order, page_size x*y*z each, x fastest
};
DecodedLookup decode_lookup(const PackageReader& reader, std::uint32_t level);
// The directory only (cells left empty): what a streamed table starts from.
DecodedLookup decode_lookup_directory(const PackageReader& reader, std::uint32_t level);

class GpuLookupTable {
 public:
  // Uploads a decoded level; `automatic` picks sparse where the context has GL_ARB_sparse_texture. Needs a
  // current GL 4.5 context. Throws vxp::Error (environment) when the driver cannot hold the table (sparse
  // asked for without the extension, a texture larger than the driver allows).
  GpuLookupTable(const DecodedLookup& decoded, LookupBackend backend);
  // decode_lookup, then upload.
  GpuLookupTable(const PackageReader& reader, std::uint32_t level, LookupBackend backend)
      : GpuLookupTable(decode_lookup(reader, level), backend) {}
  // A table of the level `directory` describes with no page resident (its cells are not read); pages come
  // with update_pages. Throws as the constructor does.
  static std::unique_ptr<GpuLookupTable> without_pages(const DecodedLookup& directory, LookupBackend backend);
  // The bytes the paged back end allocates for the level `directory` describes with `pages` of its pages
  // resident, all of them by default (a streaming budget plans with it; the sparse back end commits at most
  // as many bytes of pages, plus the driver's page rounding). Needs a context.
  static std::uint64_t planned_gpu_bytes(const DecodedLookup& directory);
  static std::uint64_t planned_gpu_bytes(const DecodedLookup& directory, std::uint64_t pages);
  ~GpuLookupTable();
  GpuLookupTable(const GpuLookupTable&) = delete;
  GpuLookupTable& operator=(const GpuLookupTable&) = delete;

  LookupBackend backend() const { return backend_; }
  std::uint32_t level() const { return level_; }
  // The #defines a program that includes lookup.glsl must be built with for this back end.
  std::vector<std::string> shader_defines() const;
  // Binds the textures and buffer of lookup.glsl and sets its uniforms on `program` (which must be in use).
  void bind(const ShaderProgram& program) const;

  // Evicts the pages `evict`, then uploads the pages `upload` (indices into the directory's entries; `cells`
  // holds their cells, page_size x*y*z each, in that order), repacking the pool where its box changes. An
  // index already resident (upload) or not resident (evict) is skipped. Throws vxp::Error (usage) for an
  // index past the directory or `cells` of the wrong size, (environment) for a pool the driver cannot hold.
  void update_pages(std::span<const std::uint32_t> evict, std::span<const std::uint32_t> upload,
                    std::span<const std::uint32_t> cells);
  bool page_resident(std::uint32_t entry) const { return slot_of_entry_.at(entry) != 0; }
  std::uint64_t page_count() const { return pages_.size(); }        // stored pages of the level
  std::uint64_t pages_resident() const { return pages_resident_; }  // of which on the GPU
  std::uint64_t gpu_bytes() const { return gpu_bytes_; }            // textures and buffer, as allocated
  // Sparse only: the driver's page size for R32UI 3D textures, and the driver pages committed.
  std::uint32_t driver_page_size(int axis) const { return driver_page_[axis]; }
  std::uint64_t driver_pages_committed() const { return driver_pages_committed_; }

  // The id of one cell read back from the GPU textures (tests; slow).
  std::uint32_t read_cell(std::uint32_t x, std::uint32_t y, std::uint32_t z) const;

 private:
  GpuLookupTable(const DecodedLookup& directory, LookupBackend backend, bool upload_all);
  // Gives the brick pool (paged) and the occupancy buffer the box of slots `pages` pages take, unless they have
  // it already. The resident pages keep their slots where the old box's slots lie in the new one as they did,
  // else they move to the first slots, in their old order: returns whether they moved.
  bool repack(std::uint32_t pages);
  std::uint64_t allocated_bytes() const;

  LookupBackend backend_;
  std::uint32_t level_;
  std::string path_;
  std::uint32_t grid_cells_ = 0;
  std::uint32_t page_[3] = {};
  std::uint32_t page_shift_[3] = {};
  std::uint32_t block_shift_[3] = {};
  std::uint32_t pages_per_axis_[3] = {};
  std::uint32_t pool_bricks_[3] = {};
  std::uint32_t words_per_page_ = 0;  // occupancy words of a page: block bits, then cell bits
  std::uint32_t block_words_ = 0;
  std::uint32_t driver_page_[3] = {};
  std::uint32_t max_3d_ = 0;
  bool commits_pages_ = false;  // sparse, and the level is a multiple of the driver page: pages are committed
  std::vector<std::array<std::uint32_t, 3>> pages_;  // page coordinate of each directory entry
  std::vector<std::uint32_t> slot_of_entry_;         // slot + 1 of each entry, 0 while not resident
  std::uint32_t slots_ = 0;                          // slots of the pool and the occupancy buffer
  std::uint64_t pages_resident_ = 0;
  std::map<std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>, std::uint32_t> driver_page_refs_;
  std::uint64_t driver_pages_committed_ = 0;
  std::uint64_t gpu_bytes_ = 0;
  unsigned page_table_ = 0;
  unsigned cells_ = 0;  // brick pool (paged) or the level's sparse table
  unsigned occupancy_ = 0;
};

}  // namespace vxp
