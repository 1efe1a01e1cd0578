// Every per-level section of a package, built from runs of each level's cells in Morton order (octree_stream.h)
// as they come, and written in the package's order once every level is complete:
//   svo_nodes[0 .. L-1], lod_points[0 .. L], surface_offsets[0 .. L], then per level page_directory,
//   lookup_pages, coarse_occupancy.
// Appending is serial (the delta planes, the occupancy code, the lookup page of each cell); writing compresses the
// sections in parallel: lookup pages on TBB's threads, then each level's points as one zstd frame on
// `zstd_workers` of zstd's threads (the same bytes for any number of workers, zstd_stream.h). CPU time goes to the
// stage that owns each section: build-svo (svo_nodes), extract-lod-points (lod_points, surface_offsets),
// bake-lookup (page_directory, lookup_pages, coarse_occupancy).
// Memory: ~16 bytes a cell of every level (14 of delta planes, one offset, one mask, ~0.4 of codes) until
// written, plus the compressed sections.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "tools/lookup/lookup_builder.h"
#include "tools/svo/octree_stream.h"
#include "vxp/formats/codec.h"
#include "vxp/formats/lod_points_codec.h"

namespace vxp {

class PackageWriter;
class StageClock;

// zstd level of the points and offsets: the delta planes of a level are the bulk of a package (three quarters of
// its raw bytes), and level 3 compresses them 4x faster than level 9 for 5% more bytes (Bunny level 10, one
// thread: 360 against 93 MB/s, 5.72 against 5.46 MB). The small sections keep kDefaultZstdLevel.
inline constexpr int kPointsZstdLevel = 3;

struct LevelSectionsOptions {
  bool svo_nodes = true;   // build-svo's section
  bool lod_points = true;  // extract-lod-points' sections: lod_points and surface_offsets
  bool lookup = true;      // bake-lookup's sections
  pkg::Codec points_codec = pkg::Codec::zstd;
  unsigned normal_bits = kDefaultNormalBits;
  LookupOptions lookup_options;
  // Levels up to this one keep their point records for the caller (the proxy's level); -1: none.
  int keep_records_up_to = -1;
  // The finest level keeps its Morton codes for the caller (every level's proxy is built from them; 8 bytes a
  // finest cell).
  bool keep_finest_codes = false;
  // zstd's own threads for the largest sections (>= 1 keeps the bytes the same for every count).
  int zstd_workers = 1;
};

class LevelSections {
 public:
  // Throws vxp::Error (usage) for lookup options that check_lookup_options refuses.
  LevelSections(std::uint32_t finest_level, const LevelSectionsOptions& options);
  ~LevelSections();

  // The next cells of `level`, after every cell appended to that level before (any order between levels).
  void append(std::uint32_t level, const LevelRun& run, StageClock* clock = nullptr);
  // runs[k] to level `finest_of_runs - k` (a subtree's levels, octree_stream.h), each stage's time measured once.
  void append(std::uint32_t finest_of_runs, std::span<const LevelRun> runs, StageClock* clock = nullptr);
  std::uint64_t count(std::uint32_t level) const;
  // The records of a level up to keep_records_up_to.
  const std::vector<PointRecord>& records(std::uint32_t level) const;
  // The finest level's cells in ascending Morton order, with keep_finest_codes, handed over (empty afterwards).
  std::vector<std::uint64_t> take_finest_codes() { return std::move(finest_codes_); }

  // Compresses and appends the sections (see above) to `writer`; CPU time per kind into `clock` (if any).
  void write(PackageWriter& writer, StageClock* clock = nullptr);

 private:
  void compress_points(StageClock* clock);
  struct Level;
  std::uint32_t finest_;
  LevelSectionsOptions options_;
  std::vector<std::unique_ptr<Level>> levels_;
  std::vector<std::uint64_t> finest_codes_;
};

// Appends every level of an octree built in memory (build_svo).
void append_octree(LevelSections& sections, const SparseVoxelOctree& svo, const RecordOptions& options);

}  // namespace vxp
