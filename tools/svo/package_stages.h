// The package stages as library calls: each reads its input (the voxelize .vdb, or the package itself),
// computes, and rewrites the package keeping every section it does not own (SPEC.md, "Writing";
// tools/common/package_update.h).
//
//   build-svo           VDB -> svo_nodes[0..L-1]
//   extract-lod-points  VDB -> lod_points[0..L] and surface_offsets[0..L]
//   bake-lookup         lod_points -> page_directory, lookup_pages, coarse_occupancy of every level
#include "tools/common/package_update.h"
#include "tools/lookup/bake_lookup.h"
#include "tools/proxy/proxy_stage.h"
//
// Each also writes the metadata section (grid, bounds, source) and records its version and parameters
// under metadata "stages", and reports the sections it wrote from the table of contents the writer returns.
// Running a stage on a package made from another grid is bad input. `vxp convert` does not go through these
// (tools/convert/convert.h streams every stage into one write); write_converted_package is the same write from
// an octree built in memory, and gives convert's bytes for the same voxels.
#pragma once

#include <filesystem>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "package_sections.h"
#include "sparse_voxel_octree.h"
#include "tools/common/package_update.h"
#include "tools/lookup/bake_lookup.h"
#include "tools/proxy/proxy_stage.h"
#include "tools/voxelize/voxelize.h"
#include "vxp/formats/materials.h"
#include "vxp/formats/metadata.h"

namespace vxp {

// The set voxels of the grid set with their attributes (uniform attributes read as the grid's background).
std::vector<FinestVoxel> finest_voxels(const VoxelGridSet& grids);
// Metadata describing the grid set's source, bounds and grid, with the voxelize stage's record.
Metadata package_metadata(const VoxelGridSet& grids);

// The octree of the grid set (the common first step of build-svo and extract-lod-points).
SparseVoxelOctree octree_of(const VoxelGridSet& grids);

// Each returns what it wrote: {"stage", "sections": {label: stored bytes}, ...}.
nlohmann::json run_build_svo(const SparseVoxelOctree& svo, Metadata metadata, const std::filesystem::path& package);
// `normal_bits`: per octahedral component at rest (lod_points_codec.h). The stage owns the materials section too
// (the points' material indices name its entries): written where `materials` is not empty, dropped otherwise.
nlohmann::json run_extract_lod_points(const SparseVoxelOctree& svo, Metadata metadata, pkg::Codec codec,
                                      const std::filesystem::path& package, unsigned normal_bits = kDefaultNormalBits,
                                      std::span<const MaterialParameters> materials = {});

// The stages' metadata records.
nlohmann::json build_svo_record();
nlohmann::json lod_points_record(pkg::Codec codec, unsigned normal_bits);

struct ConvertOptions {
  pkg::Codec points_codec = pkg::Codec::zstd;
  unsigned normal_bits = kDefaultNormalBits;  // lod_points normals at rest (lod_points_codec.h)
  LookupOptions lookup;
  ProxyOptions proxy;
  std::vector<MaterialParameters> materials;  // the materials section (VoxelGridSet::materials); empty: none
};
// convert's package in one write from an octree built in memory: metadata, svo_nodes, lod_points and
// surface_offsets, the lookup tables of every level and the proxy. Returns per stage {"stage", "seconds"}, in
// order.
nlohmann::json write_converted_package(const SparseVoxelOctree& svo, Metadata metadata, const ConvertOptions& options,
                                       const std::filesystem::path& package);

}  // namespace vxp
