// The octree's sections from an octree built in memory (build_svo), for the callers that have one (tests, the
// runtime's test packages): svo_nodes and lod_points with its surface_offsets. The stages stream instead
// (level_sections.h); both write the same bytes for the same voxels.
// - svo_nodes[l] for l < L: the child masks of level l in Morton order (SPEC.md, "svo_nodes");
// - lod_points[l] for every l: the level's cells as point records, same order (so node i of level l and
//   point i of lod_points[l] are one cell: an octree traversal finds attributes by index), stored compactly
//   (vxp/formats/lod_points_codec.h), with surface_offsets[l] beside it (vxp/formats/surface_offsets.h);
// - the paged lookup table of each level: tools/lookup/lookup_builder.h (write_lookup_level).
#pragma once

#include <cstdint>
#include <vector>

#include "sparse_voxel_octree.h"
#include "tools/lookup/lookup_builder.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/package_layout.h"

namespace vxp {

class PackageWriter;

// Appends svo_nodes[0 .. L-1].
void write_svo_nodes(PackageWriter& writer, const SparseVoxelOctree& svo, pkg::Codec codec = pkg::Codec::zstd);

// The point records of one level: cell, unit normal, uv, albedo (linear -> sRGB8), material.
std::vector<PointRecord> lod_point_records(const SvoLevel& level);
// Appends lod_points[0 .. L] and surface_offsets[0 .. L], normals at rest rounded to `normal_bits` per
// octahedral component.
void write_lod_points(PackageWriter& writer, const SparseVoxelOctree& svo, pkg::Codec codec = pkg::Codec::zstd,
                      unsigned normal_bits = kDefaultNormalBits);

// Linear [0,1] -> sRGB8 (IEC 61966-2-1), rounded: lround(255 * srgb(c)), computed from a table of the 255
// thresholds of that very formula (exact, and no pow per call).
std::uint8_t linear_to_srgb8(float linear);

}  // namespace vxp
