// The voxelize stage: conservative (26-separating) surface voxelization of a triangle soup at level L, with a
// normal, uv, base colour and material id per voxel, into OpenVDB grids; and the .vdb file that carries them to
// the next stage.
//
// A voxel is set if and only if some triangle meets its closed cell: the separating axis test (Akenine-Moeller)
// evaluated in double precision in voxel coordinates; inputs whose coordinates are small dyadic numbers (a box on
// cell boundaries) are decided exactly, others to within double rounding (about 1e-12 voxels).
//
// Per voxel attributes, from the parts of the triangles inside the closed cell (Sutherland-Hodgman clipping):
// - normal: the area-weighted mean of the unit normals of those parts: the file's own normals (glTF NORMAL, OBJ vn,
//   PLY nx ny nz) interpolated at the part's centroid where it has them, as the mesh reference draws them, else
//   the triangle's normal (its winding gives its side).
//   Where the parts nearly cancel (|sum of area-weighted normals| < 1/4 of their total area: the two sides of a
//   thin sheet, or a sharp fold, share the voxel), the normal of the largest part is used instead, so the voxel
//   shows one side rather than a meaningless average. A cell touched only along an edge or at a point (zero
//   area inside) weighs those parts equally: the mean unit normal of the triangles touching it (and the mean of
//   their colours and centroids), the same test for cancelling sides.
// - uv: the texture coordinates at the centroid of the largest part (never averaged: that would mix uv charts
//   across seams); where materials differ, the largest part of the voxel's material. glTF convention, v down.
// - albedo: the area-weighted mean, in linear RGB, of (material factor x texture sampled bilinearly at the uv of
//   each part's centroid x the vertex colour interpolated there), glTF's base colour.
// A material with alpha mode MASK keeps only the parts that are opaque somewhere: alpha (factor x texture x vertex
// colour) at or above the cutoff at the part's centroid or at one of its vertices; a voxel is set only where such
// a part touches it, and only those parts give it attributes.
// - material: the material covering most of the cell: the largest sum of its parts' areas (a cell met only along
//   edges or at points: the most parts), never a blend; ties go to the material met first in triangle order.
// - centroid (where the surface lies in the cell, for sub-voxel accuracy): the area-weighted centroid of the
//   parts (zero area: the mean of their centroids), relative to the cell's centre, in voxels.
// Ties between parts are broken by triangle order, so the result is deterministic.
//
// An attribute that is the same on every voxel (uv of a mesh without texture coordinates; albedo of untextured
// meshes without vertex colours whose materials share one colour; material of a one-material mesh) is stored as that
// grid's background value, with no active voxels and grid metadata vxp_uniform = true: a reader's getValue(ijk) returns
// it at every voxel. Dense OpenVDB leaves cost ~100 bytes per surface voxel per Vec3 grid, so this is what keeps the
// Stanford Bunny at level 12 (57 M voxels) within 8 GiB.
//
// Triangles with a non-finite corner, and triangles of exactly zero area, are skipped and counted.
//
// Cost: the grid is cut into 32^3 tiles, triangles are binned into the tiles they meet, tiles are voxelized in
// parallel (TBB) each by one thread in triangle order (surface_voxelizer.h: how a triangle is cut into its
// cells); the output does not depend on the thread count. Memory is the OpenVDB grids (one dense leaf per 8^3
// block per non-uniform attribute: ~6 KB per Vec3 leaf, ~64 voxels per leaf on a surface) plus 2 MiB of
// scratch per thread and 8 bytes per (triangle, tile) pair. `vxp convert` does not build these grids: it
// streams the voxelizer's tiles into the package (tools/convert/).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>

#include <openvdb/openvdb.h>
#include <nlohmann/json.hpp>

#include "tools/mesh_import/mesh_import.h"
#include "vxp/formats/materials.h"
#include "vxp/formats/metadata.h"

namespace vxp {

class Progress;

struct VoxelizeOptions {
  std::uint32_t level = 8;  // 1 .. 16; 2^level voxels along the longest side of the padded bounding cube
  // Use this grid instead of the padded bounding cube (tests; re-voxelizing onto another model's grid).
  std::optional<GridTransform> grid;
  Progress* progress = nullptr;  // advanced per tile; null: none
  // Also set the voxels enclosed by the surface (see fill_interior); level <= kMaxSolidLevel.
  bool solid = false;
};

// The highest level --solid supports: it keeps one byte per voxel of the whole grid (1 GiB at level 10).
constexpr int kMaxSolidLevel = 10;

struct VoxelizeStats {
  std::uint64_t triangles = 0;            // in the soup
  std::uint64_t skipped_non_finite = 0;   // a corner with NaN or Inf
  std::uint64_t skipped_degenerate = 0;   // zero area (collinear or repeated corners)
  std::uint64_t voxels = 0;               // set voxels
  std::uint64_t thin_sheet_voxels = 0;    // voxels that took the largest part's normal (see above)
  std::uint64_t triangle_tile_pairs = 0;  // work items
  std::uint64_t interior_voxels = 0;      // added by `solid`
  std::uint64_t leaf_nodes = 0;           // 8^3 OpenVDB leaves holding the voxels (memory is ~ leaves x 20 KB)
};

// The voxel grids of one model, as written to and read from the .vdb file. Index space of every grid is voxel
// coordinates at `grid.finest_level`; each grid's transform maps index (i, j, k) to the object-space centre of
// voxel (i, j, k): origin + (ijk + 0.5) * voxel_size.
struct VoxelGridSet {
  GridTransform grid;
  std::array<double, 3> bounds_min{}, bounds_max{};  // of the finite triangles, object coordinates
  std::string source;                                // the mesh file, as given
  nlohmann::json parameters = nlohmann::json::object();

  // Read attributes with getValue() (or an accessor) at the surface grid's active voxels: a uniform attribute
  // grid (see above) has no active voxels of its own.
  openvdb::MaskGrid::Ptr surface;    // active voxels = the set voxels
  openvdb::Vec3SGrid::Ptr normal;    // unit normal
  openvdb::Vec3SGrid::Ptr uv;        // (u, v, 0)
  openvdb::Vec3SGrid::Ptr albedo;    // linear RGB
  openvdb::Int32Grid::Ptr material;  // index into the source's materials (glTF material order; OBJ: order of first use)
  // Where the surface lies in each voxel (see above), relative to the voxel's centre, in voxels; files
  // written before it existed have none (null).
  openvdb::Vec3SGrid::Ptr centroid;
  // The source's glTF metallic-roughness materials, indexed as `material` is (package_materials, mesh_import.h); empty
  // for a source without them.
  std::vector<MaterialParameters> materials;
};

// The padded bounding cube at `level`: voxel size = longest side / (2^level - 2.5), centred on the bounds, so
// that 1.25 voxels pad the longest axis on each side (at least one empty voxel, and the extremes of the mesh
// mid-cell rather than on a cell boundary, which keeps the voxel set invariant under translation and scale;
// level 1: half a voxel). Throws
// vxp::Error(bad_input) naming `source` if the soup has no finite triangle or zero extent.
GridTransform padded_bounding_grid(const TriangleSoup& soup, std::uint32_t level, const std::string& source);

// Voxelizes `soup`. Throws vxp::Error(usage) for a level out of range, vxp::Error(bad_input) naming `source`
// when no triangle is left to voxelize.
VoxelGridSet voxelize(const TriangleSoup& soup, const VoxelizeOptions& options, const std::string& source,
                      VoxelizeStats* stats = nullptr);

// Writes the grid set (the centroid grid too, where there is one) as an OpenVDB file (atomically: a temporary beside
// `path`, renamed when complete) with file metadata vxp_level (int), vxp_origin (vec3d), vxp_voxel_size (double),
// vxp_bounds_min/max (vec3d), vxp_source (string), vxp_parameters (JSON string), vxp_albedo_space = "linear",
// vxp_uv_convention, and vxp_materials (the materials section's JSON) where there are materials.
void write_voxel_vdb(const std::filesystem::path& path, const VoxelGridSet& grids);

// Adds to grids.surface every voxel that the exterior cannot reach: the exterior is flooded from the grid's
// border through voxels that are not set (26-separating surfaces are not crossed by 6-connected flooding).
// A mesh with a hole larger than a voxel has no interior. Interior voxels get no attribute values: they read
// each attribute grid's background (normal (0, 0, 0)). Returns the number added. Throws vxp::Error(usage)
// above kMaxSolidLevel.
std::uint64_t fill_interior(VoxelGridSet& grids);

// Reads a file written by write_voxel_vdb. Throws vxp::Error(bad_input) naming the file and the grid or metadata
// item that is missing or of the wrong type, or if the file is not an OpenVDB file. The centroid grid is
// optional (null when absent).
VoxelGridSet read_voxel_vdb(const std::filesystem::path& path);

// Peak resident set size of this process so far, in bytes (getrusage).
std::uint64_t peak_rss_bytes();

}  // namespace vxp
