// The sections the octree stages write into a package, and what the next stages read back:
// - svo_nodes[l] for l < L: the child masks of level l in Morton order (SPEC.md, "svo_nodes");
// - lod_points[l] for every l: the level's cells as point records, same order (so node i of level l and
//   point i of lod_points[l] are one cell: an octree traversal finds attributes by index), stored compactly
//   (vxp/formats/lod_points_codec.h);
// - page_directory[l] + lookup_pages[l] + coarse_occupancy[l]: the paged lookup table of each level.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "sparse_voxel_octree.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/package_layout.h"

namespace vxp {

class PackageReader;
class PackageWriter;

// Appends svo_nodes[0 .. L-1].
void write_svo_nodes(PackageWriter& writer, const SparseVoxelOctree& svo, pkg::Codec codec = pkg::Codec::zstd);

// The point records of one level: cell, unit normal, uv, albedo (linear -> sRGB8), material.
std::vector<PointRecord> lod_point_records(const SvoLevel& level);
// Appends lod_points[0 .. L], normals at rest rounded to `normal_bits` per octahedral component.
void write_lod_points(PackageWriter& writer, const SparseVoxelOctree& svo, pkg::Codec codec = pkg::Codec::zstd,
                      unsigned normal_bits = kDefaultNormalBits);

// Linear [0,1] -> sRGB8 (IEC 61966-2-1), rounded.
std::uint8_t linear_to_srgb8(float linear);

struct LookupOptions {
  std::array<std::uint32_t, 3> page_size{16, 16, 16};
  std::uint32_t block_size = 4;  // coarse occupancy: one bit per block^3 cells of a page
  pkg::Codec codec = pkg::Codec::zstd;
};

// Bakes the lookup table of one level from its point records (Morton order) and appends page_directory,
// lookup_pages and coarse_occupancy for that level. Throws vxp::Error (usage) for a page or block size that
// is not a power of two or does not divide the page.
void write_lookup_level(PackageWriter& writer, std::uint32_t level, std::span<const PointRecord> points,
                        const LookupOptions& options);

}  // namespace vxp
