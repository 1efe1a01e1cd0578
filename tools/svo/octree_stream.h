// The octree built bottom-up from a stream of finest voxels in Morton order, without holding the levels: the
// voxels come in subtrees (the voxelizer's tiles, or runs of a sorted .vdb), each subtree's levels are
// pre-filtered on its own (in parallel, by the caller) into section-ready runs of cells, and the subtrees'
// roots feed the few levels above them (CoarseLevels), written once the stream ends.
//
// A run holds, per cell of one level and in Morton order, what the package stores: the point record, the
// surface offset (SPEC.md "surface_offsets": the cell's mean centroid projected on the normal a reader
// decodes), and the child mask. The attribute rules are sparse_voxel_octree.h's, applied by the same
// ParentAccumulator as build_svo, so a streamed octree has build_svo's bits.
//
// Cost: a subtree of n finest voxels takes ~60 bytes a voxel while it is reduced and ~30 bytes a cell of its
// runs until they are appended; CoarseLevels holds the cells above the subtrees (a 32^3 subtree: one cell in
// 32768 finest cells' worth of grid).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "tools/svo/sparse_voxel_octree.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"

namespace vxp {

// A cell of some level with its pre-filtered sums.
struct LevelCell {
  std::uint64_t code = 0;  // Morton code at its level
  SvoCell cell;
  std::uint8_t child_mask = 0;  // 0 at the finest level
};

// Consecutive cells of one level, in Morton order, as the sections need them.
struct LevelRun {
  std::vector<std::uint64_t> codes;
  std::vector<PointRecord> records;
  std::vector<std::int8_t> offsets;
  std::vector<std::uint8_t> child_masks;  // empty at the finest level

  std::size_t size() const { return codes.size(); }
  void clear();
};

struct RecordOptions {
  unsigned normal_bits = kDefaultNormalBits;  // the normals at rest, along which surface offsets are measured
};

// The point record of a cell (linear albedo -> sRGB8, octahedral normal, unorm16 uv).
PointRecord point_record(std::uint64_t code, const SvoCell& cell);
// The surface offset of a cell whose record is `record`: its foot point along the normal a reader decodes.
std::int8_t surface_offset(const SvoCell& cell, const PointRecord& record, const RecordOptions& options);
// Appends a cell (record, offset and, where `with_mask`, its child mask) to `run`.
void append_cell(LevelRun& run, const LevelCell& cell, bool with_mask, const RecordOptions& options);

// The levels of one subtree of `depth` levels from its finest cells (Morton order, all below one cell `depth`
// levels up): runs[k] holds the level k above the finest for k = 0 .. depth - 1; the root (with its child mask
// and sums) is returned for the levels above. Throws nothing for an empty subtree (runs empty, root unset).
struct SubtreeLevels {
  std::vector<LevelRun> runs;
  LevelCell root;
};
void build_subtree(std::span<const LevelCell> finest, unsigned depth, const RecordOptions& options, SubtreeLevels& out);

// The levels 0 .. base_level from the subtrees' roots, given in Morton order. A parent is finished when a
// root of another parent arrives, or at finish().
class CoarseLevels {
 public:
  CoarseLevels(std::uint32_t base_level, const RecordOptions& options);
  void add(const LevelCell& root);
  // Finishes the open parents; runs()[l] is then the whole of level l for l <= base_level.
  void finish();
  std::vector<LevelRun>& runs() { return runs_; }

 private:
  void push(std::uint32_t level, const LevelCell& cell);
  struct Open {
    bool active = false;
    std::uint64_t code = 0;
    ParentAccumulator parent;
  };
  std::uint32_t base_;
  RecordOptions options_;
  std::vector<LevelRun> runs_;
  std::vector<Open> open_;  // per level below base
};

}  // namespace vxp
