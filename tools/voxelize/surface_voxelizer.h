// The voxelizer's core: conservative surface voxelization of a triangle soup tile by tile, each tile's voxels
// finished with their attributes and handed out in Morton order, so that the tiles in Morton order are the
// whole level in Morton order without a global sort. `voxelize()` (voxelize.h) puts the tiles into OpenVDB
// grids for the .vdb file; `vxp convert` streams them straight into the octree and the package.
//
// Which voxels are set, and the attribute rules, are those of voxelize.h. How it is computed:
// - Triangles are binned into the 32^3 tiles whose closed box they meet (separating axis test), and the
//   pairs sorted by (tile Morton code, triangle), so a tile sees its triangles in soup order.
// - In a tile, a triangle is cut into the cells it meets by successive single-plane clips: into slabs along
//   one axis u, each slab into columns along v, each column into cells along the triangle's dominant axis w
//   (u, v, w a rotation of x, y, z). The slabs and columns are grown by 1e-7 voxel on each side, far above the
//   rounding of the clipped vertices (about 1e-11 voxel) so that no cell the triangle meets is lost; the cells
//   along w are cut exactly. A piece of more than 1e-5 voxel^2 (a growth of 1e-7 adds at most 2e-6) proves its
//   cell met; a smaller one is decided by the separating axis test in double, exactly as before. Each cell
//   costs two clips of a polygon of a few vertices and one area/centroid sum, where clipping the triangle to
//   each cell from scratch cost six clips of up to nine vertices.
// - Triangles reaching more than 2^24 voxels outside the grid (possible with an explicit grid only) take the
//   cell-by-cell path (separating axis test per cell of each column, then clipping to the unit cell), whose
//   precision does not depend on how far the corners are.
// - Per cell the parts accumulate in single precision (area-weighted normal, centroid and colour, the largest
//   part: one 64-byte cache line), in a dense 32^3 scratch (2 MiB, cache-sized) indexed by Morton code with a
//   bit per used cell, so that finishing a tile walks the used cells in Morton order. Where materials differ
//   between triangles, a second 32^3 scratch (2.6 MiB) tallies each cell's area per material.
//
// Deterministic: a tile's voxels depend only on its triangles in soup order, whatever thread runs it.
// Memory: 8 bytes per (triangle, tile) pair, the prepared triangles (~120 bytes each), and 2 MiB of scratch
// per thread (4.6 MiB where materials differ). Measured (Stanford Bunny, 2 threads, the same run): level 11, 14.3 M
// voxels, 2.0 s of CPU where meshToVolume takes 17.0 (docs/BENCHMARKS.md, "Conversion").
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>

#include "tools/mesh_import/mesh_import.h"
#include "vxp/formats/metadata.h"

namespace vxp {

class Progress;
struct VoxelizeOptions;
struct VoxelizeStats;

// One set voxel with its attributes (voxelize.h), as a tile hands it out.
struct SurfaceVoxel {
  std::uint64_t code = 0;     // Morton code of the cell at the finest level (x in the lowest bit)
  glm::vec3 normal{0, 0, 1};  // unit
  glm::vec3 albedo{1};        // linear RGB
  glm::vec2 uv{0};            // glTF convention
  std::int32_t material = 0;  // index into the soup's materials
  glm::vec3 centroid{0};      // where the surface lies in the cell: relative to its centre, in voxels
};

// Which attributes are the same on every voxel (voxelize.h): the VDB file keeps them as a grid's background.
struct UniformAttributes {
  bool uv = false, albedo = false, material = false;
  glm::vec3 albedo_value{1.0f};
  std::int32_t material_value = 0;
};

class SurfaceVoxelizer {
 public:
  // Prepares the triangles (voxel coordinates; non-finite and zero-area ones skipped and counted) and bins
  // them into tiles. Throws vxp::Error as voxelize() does.
  SurfaceVoxelizer(const TriangleSoup& soup, const VoxelizeOptions& options, const std::string& source);
  ~SurfaceVoxelizer();
  SurfaceVoxelizer(const SurfaceVoxelizer&) = delete;
  SurfaceVoxelizer& operator=(const SurfaceVoxelizer&) = delete;

  const GridTransform& grid() const { return grid_; }
  // Of the finite triangles, object coordinates.
  const std::array<double, 3>& bounds_min() const { return bounds_min_; }
  const std::array<double, 3>& bounds_max() const { return bounds_max_; }
  const UniformAttributes& uniform() const { return uniform_; }

  // Non-empty tiles, in Morton order of their position; each covers (2^tile_bits())^3 cells (the whole grid
  // below level 5).
  std::size_t tile_count() const { return tile_starts_.size() - 1; }
  int tile_bits() const { return tile_bits_; }
  // The Morton code of tile `i` among tiles; its voxels' codes are (tile code << 3 tile_bits) | local code.
  std::uint64_t tile_code(std::size_t i) const;

  // Appends the voxels of tile `i` to `out`, in Morton order. Thread-safe; polls the interrupt flag. Advances
  // `progress` (if any) by the tile's share of the triangles.
  void voxelize_tile(std::size_t i, std::vector<SurfaceVoxel>& out, Progress* progress = nullptr) const;

  // Counts so far: triangles, skipped, pairs, and (as tiles finish) voxels and thin-sheet voxels.
  VoxelizeStats stats() const;

 private:
  struct Impl;
  GridTransform grid_;
  std::array<double, 3> bounds_min_{}, bounds_max_{};
  UniformAttributes uniform_;
  int tile_bits_ = 0;
  std::vector<std::size_t> tile_starts_;
  Impl* impl_;
};

}  // namespace vxp
