// Shared by the proxy tests: blocks of cells and boxes given in cells of a level, the levels of a voxelized
// mesh, and an independent enclosure check by generalized winding numbers at cell corners.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include <glm/vec3.hpp>

#include "tools/voxelize/voxelize.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp::test {

// The cells [lo, hi)^3, ascending Morton codes.
std::vector<std::uint64_t> block_cells(std::uint32_t lo, std::uint32_t hi);
// The cells of a list, ascending Morton codes.
std::vector<std::uint64_t> cells_of(std::span<const glm::u32vec3> cells);

// The axis-aligned box [lo, hi]^3, given in cells of `level`, as a closed outward mesh in normalized coordinates.
ProxyMesh box_in_cells(std::uint32_t level, double lo, double hi);

// The occupied cells of every level 0 .. finest of a voxelization (the octree's levels).
struct VoxelLevels {
  std::vector<std::vector<std::uint64_t>> codes;
  std::vector<std::span<const std::uint64_t>> spans() const { return {codes.begin(), codes.end()}; }
};
VoxelLevels voxel_levels(const VoxelGridSet& grids);

// Independent of enclosure_check.h: every corner of up to `sample` occupied cells of `level` (evenly spread
// over the codes; all of them when there are fewer) has a generalized winding number >= 1/2. Returns the number
// of corners outside.
std::uint64_t corners_outside(const ProxyMesh& proxy, std::span<const std::uint64_t> codes, std::uint32_t level,
                              std::size_t sample);

}  // namespace vxp::test
