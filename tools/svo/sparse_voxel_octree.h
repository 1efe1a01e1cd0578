// The build-svo stage: the sparse voxel octree of a voxelized object, levels 0..L, with attributes
// pre-filtered from the children (paper 3.1). Each level is the list of its occupied cells in Morton
// order; a cell at level l is occupied iff one of its 8 children at level l+1 is (2x2x2 OR-reduction).
//
// Pre-filtering, bottom-up, each parent from its children:
// - normal: the sum of the children's normal sums, where a finest voxel's normal sum is its unit normal,
//   so a parent's normal is the mean of the finest normals it stands for (weighted by voxel count).
//   Where that sum nearly cancels (|sum| < 1/4 of the weight: the two sides of a thin sheet), the parent
//   takes the normal of its heaviest child, so it shows one side rather than a meaningless average.
// - albedo: the mean, in linear RGB, of the finest voxels it stands for.
// - uv and material: those of the representative child, the heaviest one (most finest voxels; ties go to
//   the first in Morton order). uv is never averaged: that would mix texture charts across seams.
// - where the surface lies (sub-voxel accuracy, SPEC.md "surface_offsets"): the mean of the finest voxels'
//   centroids (voxelize.h), as a point in the cell; the package stores its distance from the cell's centre
//   along the cell's normal.
//
// Every path that builds levels (build_svo here, the streamed subtrees of octree_stream.h) adds children with
// ParentAccumulator, so they give the same bits. Deterministic: the result depends only on the set of
// voxels, not on their order or the thread count.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

namespace vxp {

struct FinestVoxel {
  glm::u32vec3 cell{0};       // 0 .. 2^L - 1
  glm::vec3 normal{0, 0, 1};  // unit
  glm::vec2 uv{0};
  glm::vec3 albedo{1};  // linear RGB
  std::uint16_t material = 0;
  glm::vec3 centroid{0};  // where the surface lies in the voxel, relative to its centre, in voxels
};

struct SvoCell {
  glm::vec3 normal_sum{0};  // sum of the unit normals of the finest voxels it stands for
  glm::vec3 albedo_sum{0};  // sum of their linear albedo
  glm::vec2 uv{0};
  std::uint32_t weight = 0;  // finest voxels it stands for
  std::uint16_t material = 0;
  // Sum of the finest voxels' centroids, each relative to this cell's centre, in this cell's units.
  glm::vec3 foot_sum{0};

  glm::vec3 normal() const;  // unit
  glm::vec3 albedo() const { return weight ? albedo_sum / float(weight) : albedo_sum; }
  // Where the surface lies in the cell: the mean centroid, relative to its centre, in cell units.
  glm::vec3 foot() const { return weight ? foot_sum / float(weight) : foot_sum; }
};

// A finest voxel as a cell of the octree (weight 1).
SvoCell finest_cell(const FinestVoxel& voxel);

// The children of one parent, added in Morton order (child c = x + 2y + 4z), then finish(): the pre-filter
// rules above.
class ParentAccumulator {
 public:
  void add(unsigned child, const SvoCell& cell);
  SvoCell finish() const;
  std::uint8_t mask() const { return mask_; }
  bool empty() const { return mask_ == 0; }

 private:
  SvoCell sum_;
  std::uint8_t mask_ = 0;
  std::uint32_t heaviest_weight_ = 0;
  glm::vec3 heaviest_normal_sum_{0};  // its normal is needed only where the children's normals cancel
};

struct SvoLevel {
  std::vector<std::uint64_t> codes;  // Morton codes of the occupied cells, ascending
  std::vector<SvoCell> cells;        // same order
  // For levels above the finest: bit c of child_masks[i] set iff child c (x + 2y + 4z) of cell i is
  // occupied. The children of cell i are the next level's cells [first, first + popcount), first being the
  // sum of the popcounts before i.
  std::vector<std::uint8_t> child_masks;
};

struct SparseVoxelOctree {
  std::uint32_t finest_level = 0;
  std::vector<SvoLevel> levels;  // index = level, 0 .. finest_level

  std::uint64_t voxel_count(std::uint32_t level) const { return levels.at(level).codes.size(); }
};

// Builds levels 0..finest_level from the finest voxels (any order). Throws vxp::Error (bad_input) for a
// cell outside the grid or a cell given twice, naming it.
SparseVoxelOctree build_svo(std::span<const FinestVoxel> voxels, std::uint32_t finest_level);

}  // namespace vxp
