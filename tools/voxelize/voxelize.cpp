// voxelize(): the surface voxelizer's tiles (surface_voxelizer.h) put into OpenVDB grids, one dense leaf per 8^3
// block of a tile, built by the thread that voxelized the tile and handed to the trees under a lock.
#include "tools/voxelize/voxelize.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>

#include "tools/common/interrupt.h"
#include "tools/common/progress.h"
#include "tools/voxelize/surface_voxelizer.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"

namespace vxp {
namespace {

constexpr std::uint32_t kMaxLevel = 16;

bool finite(const std::array<double, 3>& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]);
}

using MaskLeaf = openvdb::MaskGrid::TreeType::LeafNodeType;
using Vec3Leaf = openvdb::Vec3SGrid::TreeType::LeafNodeType;
using Int32Leaf = openvdb::Int32Grid::TreeType::LeafNodeType;

// The leaves of one tile, built without touching the shared trees.
struct TileLeaves {
  std::vector<std::unique_ptr<MaskLeaf>> surface;
  std::vector<std::unique_ptr<Vec3Leaf>> normal, uv, albedo, centroid;
  std::vector<std::unique_ptr<Int32Leaf>> material;
};

openvdb::Vec3f vdb(const glm::vec3& v) { return {v.x, v.y, v.z}; }

}  // namespace

GridTransform padded_bounding_grid(const TriangleSoup& soup, std::uint32_t level, const std::string& source) {
  if (level < 1 || level > kMaxLevel)
    throw Error(ErrorKind::usage,
                "--level " + std::to_string(level) + " is out of range (1 to " + std::to_string(kMaxLevel) + ")");
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    const auto* c = &soup.corners[3 * t];
    if (!finite(c[0]) || !finite(c[1]) || !finite(c[2])) continue;
    for (int k = 0; k < 3; ++k)
      for (int a = 0; a < 3; ++a) {
        lo[a] = std::min(lo[a], c[k][a]);
        hi[a] = std::max(hi[a], c[k][a]);
      }
  }
  if (!(lo.x <= hi.x)) throw_bad_input(source, "", "no triangle has finite coordinates");
  const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
  if (!(extent > 0) || !std::isfinite(extent))
    throw_bad_input(source, "", "the mesh has zero extent (all corners coincide)");
  const double cells = std::ldexp(1.0, static_cast<int>(level));
  GridTransform grid;
  grid.finest_level = level;
  // 1.25 voxels of padding on each side of the longest axis: the mesh's extremes sit inside a cell, never on a
  // cell boundary, where the last rounding bit of a translated or scaled copy would decide the border layer.
  grid.voxel_size = extent / (level >= 2 ? cells - 2.5 : 1.0);
  for (int a = 0; a < 3; ++a) grid.origin[a] = 0.5 * (lo[a] + hi[a]) - 0.5 * cells * grid.voxel_size;
  return grid;
}

VoxelGridSet voxelize(const TriangleSoup& soup, const VoxelizeOptions& options, const std::string& source,
                      VoxelizeStats* stats_out) {
  openvdb::initialize();
  if (options.solid) {
    const std::uint32_t level = options.grid ? options.grid->finest_level : options.level;
    if (level > static_cast<std::uint32_t>(kMaxSolidLevel))
      throw Error(ErrorKind::usage, "--solid works up to level " + std::to_string(kMaxSolidLevel));
  }
  const SurfaceVoxelizer voxelizer(soup, options, source);
  const UniformAttributes& uniform = voxelizer.uniform();
  VoxelGridSet result;
  result.materials = package_materials(soup);
  result.surface = openvdb::MaskGrid::create(false);
  result.normal = openvdb::Vec3SGrid::create(openvdb::Vec3f(0.0f));
  result.uv = openvdb::Vec3SGrid::create(openvdb::Vec3f(0.0f));
  result.albedo = openvdb::Vec3SGrid::create(uniform.albedo ? vdb(uniform.albedo_value) : openvdb::Vec3f(0.0f));
  result.material = openvdb::Int32Grid::create(uniform.material ? uniform.material_value : -1);
  result.centroid = openvdb::Vec3SGrid::create(openvdb::Vec3f(0.0f));
  if (uniform.uv) result.uv->insertMeta("vxp_uniform", openvdb::BoolMetadata(true));
  if (uniform.albedo) result.albedo->insertMeta("vxp_uniform", openvdb::BoolMetadata(true));
  if (uniform.material) result.material->insertMeta("vxp_uniform", openvdb::BoolMetadata(true));

  const int tile_bits = voxelizer.tile_bits();
  const int leaves_per_axis = std::max(1, (1 << tile_bits) >> 3);
  const std::size_t slots = static_cast<std::size_t>(leaves_per_axis) * leaves_per_axis * leaves_per_axis;
  std::mutex merge_mutex;
  tbb::enumerable_thread_specific<std::vector<SurfaceVoxel>> voxels_per_thread;
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, voxelizer.tile_count(), 1), [&](const tbb::blocked_range<std::size_t>& range) {
        std::vector<SurfaceVoxel>& voxels = voxels_per_thread.local();
        for (std::size_t g = range.begin(); g != range.end(); ++g) {
          voxels.clear();
          voxelizer.voxelize_tile(g, voxels, options.progress);
          const glm::ivec3 tile_lo = glm::ivec3(morton_decode(voxelizer.tile_code(g))) << tile_bits;
          TileLeaves leaves;
          leaves.surface.resize(slots);
          leaves.normal.resize(slots);
          leaves.centroid.resize(slots);
          if (!uniform.uv) leaves.uv.resize(slots);
          if (!uniform.albedo) leaves.albedo.resize(slots);
          if (!uniform.material) leaves.material.resize(slots);
          for (const SurfaceVoxel& v : voxels) {
            const glm::ivec3 cell(morton_decode(v.code));
            const openvdb::Coord ijk(cell.x, cell.y, cell.z);
            const glm::ivec3 local = (cell - tile_lo) >> 3;
            const std::size_t slot =
                (static_cast<std::size_t>(local.z) * leaves_per_axis + local.y) * leaves_per_axis + local.x;
            const openvdb::Index offset = MaskLeaf::coordToOffset(ijk);
            if (!leaves.surface[slot]) {
              const openvdb::Coord leaf_origin(ijk.x() & ~7, ijk.y() & ~7, ijk.z() & ~7);
              leaves.surface[slot] = std::make_unique<MaskLeaf>(leaf_origin, false);
              leaves.normal[slot] = std::make_unique<Vec3Leaf>(leaf_origin, result.normal->background());
              leaves.centroid[slot] = std::make_unique<Vec3Leaf>(leaf_origin, result.centroid->background());
              if (!uniform.uv) leaves.uv[slot] = std::make_unique<Vec3Leaf>(leaf_origin, result.uv->background());
              if (!uniform.albedo)
                leaves.albedo[slot] = std::make_unique<Vec3Leaf>(leaf_origin, result.albedo->background());
              if (!uniform.material)
                leaves.material[slot] = std::make_unique<Int32Leaf>(leaf_origin, result.material->background());
            }
            leaves.surface[slot]->setValueOn(offset);
            leaves.normal[slot]->setValueOn(offset, vdb(v.normal));
            leaves.centroid[slot]->setValueOn(offset, vdb(v.centroid));
            if (!uniform.uv) leaves.uv[slot]->setValueOn(offset, openvdb::Vec3f(v.uv.x, v.uv.y, 0.0f));
            if (!uniform.albedo) leaves.albedo[slot]->setValueOn(offset, vdb(v.albedo));
            if (!uniform.material) leaves.material[slot]->setValueOn(offset, v.material);
          }
          std::lock_guard<std::mutex> lock(merge_mutex);
          for (std::size_t slot = 0; slot < slots; ++slot) {
            if (!leaves.surface[slot]) continue;
            result.surface->tree().addLeaf(leaves.surface[slot].release());
            result.normal->tree().addLeaf(leaves.normal[slot].release());
            result.centroid->tree().addLeaf(leaves.centroid[slot].release());
            if (!uniform.uv) result.uv->tree().addLeaf(leaves.uv[slot].release());
            if (!uniform.albedo) result.albedo->tree().addLeaf(leaves.albedo[slot].release());
            if (!uniform.material) result.material->tree().addLeaf(leaves.material[slot].release());
          }
        }
      });

  result.grid = voxelizer.grid();
  VoxelizeStats stats = voxelizer.stats();
  if (options.solid) stats.interior_voxels = fill_interior(result);
  stats.voxels = result.surface->activeVoxelCount();
  stats.leaf_nodes = result.surface->tree().leafCount();
  if (stats_out) *stats_out = stats;
  result.bounds_min = voxelizer.bounds_min();
  result.bounds_max = voxelizer.bounds_max();
  result.source = source;
  result.parameters = {{"level", result.grid.finest_level}, {"solid", options.solid}};
  return result;
}

}  // namespace vxp
