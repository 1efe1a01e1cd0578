// The occupied cells of one octree level as a sparse bit mask (an OpenVDB MaskGrid in the level's cell
// coordinates), for the proxy's enclosure checks, its tightening and the gap measure: a cell test costs one
// cached leaf lookup, and a run of cells along z inside one 8^3 leaf is one masked word.
//
// Built from the level's cells in Morton order, where each 8^3 leaf is one run of 9 low code bits: one pass,
// no per-cell tree descent (Bunny level 11, 14.3 M cells: about 60 ms). Memory: one leaf (about 100 bytes) per
// occupied 8^3 block, about 1.6 bytes per surface cell.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include <openvdb/openvdb.h>

#include <glm/vec3.hpp>

namespace vxp {

class LevelOccupancy {
 public:
  using Accessor = openvdb::MaskGrid::ConstUnsafeAccessor;

  // `codes`: the level's occupied cells, strictly ascending Morton codes (as in lod_points).
  LevelOccupancy(std::uint32_t level, std::span<const std::uint64_t> codes);

  std::uint32_t level() const { return level_; }
  std::uint32_t cells_per_axis() const { return 1u << level_; }
  std::uint64_t cell_count() const { return cell_count_; }
  const openvdb::MaskGrid& grid() const { return *grid_; }
  // The 8^3 leaves, for passes over every cell (a leaf's bit (x & 7) << 6 | (y & 7) << 3 | (z & 7) is a cell).
  const std::vector<const openvdb::MaskGrid::TreeType::LeafNodeType*>& leaves() const { return leaves_; }

  // One per thread: an accessor caches the last leaf it visited and is not safe to share.
  Accessor accessor() const { return grid_->getConstUnsafeAccessor(); }
  static bool occupied(Accessor& accessor, int x, int y, int z) { return accessor.isValueOn(openvdb::Coord(x, y, z)); }
  // True if some cell of the run along `axis` through `cell` (its `axis` coordinate ignored) from `lo` to `hi`
  // (inclusive) is occupied; cells outside the grid are empty. One masked word per leaf for a run along z,
  // one per leaf and cell along y or x.
  bool any_in_run(Accessor& accessor, int axis, std::array<int, 3> cell, int lo, int hi) const;
  // Along the ray o + s d (cells of this level; d of unit length for s in cells), the distance s in [s0, s1] at
  // which the ray enters its first occupied cell, or NaN if it meets none: a 3D DDA (Amanatides-Woo) that
  // starts in the cell the ray enters at s0.
  double first_occupied(Accessor& accessor, const glm::dvec3& o, const glm::dvec3& d, double s0, double s1) const;

 private:
  std::uint32_t level_;
  std::uint64_t cell_count_;
  openvdb::MaskGrid::Ptr grid_;
  std::vector<const openvdb::MaskGrid::TreeType::LeafNodeType*> leaves_;  // in Morton order of their origins
};

// The cells of the parent level (code >> 3, each once), in Morton order.
std::vector<std::uint64_t> parent_codes(std::span<const std::uint64_t> codes);

}  // namespace vxp
