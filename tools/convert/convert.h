// vxp convert as a library call: mesh in, package out, every offline stage streamed into one atomic write.
// What `vxp convert MESH -o PKG` runs, and every item of a batch (local or on Slurm).
//
// The stages, and what flows between them (convert.cpp reads as this list):
//   import          the mesh file -> a triangle soup (tools/mesh_import)
//   voxelize        the soup -> 32^3 tiles of voxels with their attributes, in Morton order, on every core
//                   (tools/voxelize/surface_voxelizer.h)
//   octree          each tile's voxels -> the levels of its subtree, pre-filtered, as section-ready runs; the
//                   tiles' roots -> the levels above them (tools/svo/octree_stream.h)
//   sections        the runs, in Morton order -> delta planes, occupancy codes, lookup pages and child masks of
//                   every level (tools/svo/level_sections.h, tools/lookup/lookup_builder.h)
//   simplify-proxy  the proxy level's points -> the enclosing proxy mesh (tools/proxy)
//   write           the sections compressed in parallel, the metadata, one package (PackageWriter)
// Voxelize and octree run per tile on TBB's threads, sections in tile order on one, through one pipeline
// (tools/common/ordered_pipeline.h) that keeps at most four tiles per thread in flight, so no stage holds a
// full-resolution copy of the voxels: what grows with the level is the sections themselves (~16 bytes a voxel
// before compression). OpenVDB grids are not built (`vxp voxelize` writes them for other tools).
//
// Deterministic: tiles are voxelized alone and consumed in order, pages compressed alone, points with zstd's
// thread-count-independent format; the same input and parameters give the same bytes whatever --threads says.
// Interruptible: the stages poll tools/common/interrupt.h between tiles and sections; the package's temporary
// file is removed on the way out.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>

#include <nlohmann/json.hpp>

#include "tools/convert/provenance.h"
#include "tools/mesh_import/mesh_import.h"

namespace vxp {

struct ConversionHooks {
  bool show_progress = false;                            // a progress bar for the voxelize stage
  std::function<void(const std::string&)> warning = {};  // import warnings; null: dropped
};

// Imports `input`, converts it with `parameters` and writes `output` in one atomic package write (a killed or
// interrupted conversion leaves no file under `output`). Records metadata stage "convert"
// (provenance_record). Returns the report of `vxp convert --json`: input, output, level, triangles, voxels,
// package_bytes, bytes_per_finest_voxel, seconds, peak_rss_bytes, threads; stages: for each of import,
// voxelize, octree, build-svo, extract-lod-points, bake-lookup, simplify-proxy its CPU seconds summed over
// threads (the streamed stages overlap in time, so wall time cannot be split between them) and the peak memory
// after the phase it last worked in; phases: wall seconds and peak memory after each of import, stream (voxelize,
// octree and the sections' appends), simplify-proxy, write (compression, file); levels (per level: voxels, pages,
// bytes of each section and per voxel); warnings.
// Throws vxp::Error: bad_input for a mesh that cannot be read or holds nothing to voxelize, usage for
// impossible parameters, environment for an output that cannot be written; Interrupted after Ctrl-C.
nlohmann::json convert_mesh(const std::filesystem::path& input, const std::filesystem::path& output,
                            const ConversionParameters& parameters, const ConversionHooks& hooks = {});

// The same from a soup in memory (convert_mesh is import + this): `source` names it in the metadata and in
// messages, `convert_record` (if not null) becomes metadata stage "convert". Returns the report without
// input, triangles' warnings and the import stage.
nlohmann::json convert_soup(const TriangleSoup& soup, const std::string& source, const std::filesystem::path& output,
                            const ConversionParameters& parameters, const nlohmann::json& convert_record = nullptr,
                            const ConversionHooks& hooks = {});

}  // namespace vxp
