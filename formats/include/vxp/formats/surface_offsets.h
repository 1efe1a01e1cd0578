// Where the surface lies inside each voxel (format 2.1, SPEC.md "surface_offsets"): per level, one signed byte
// per point, in the order of lod_points[level], beside the point records rather than in them (the GPU reads
// PointRecord in place, and a 2.0 reader skips this optional section and draws the cubes as before).
//
// A point's surface is the plane with the point's decoded normal n through c + d n, c the cell's centre and d
// the offset in cells of the point's level: d = q * kSurfaceOffsetUnit, q in -127..127, so that |d| up to
// half the cell's diagonal (sqrt(3)/2, the farthest a plane through the cell can lie along n) is covered in
// steps of 0.0068 cells (rounding error at most 0.0034 cells). c + d n is the surface's foot point.
//
// The section records the TOC checksum of the lod_points section it was made for; offsets whose points were
// rewritten since (by a tool that does not know offsets) are stale and read as absent. The decoder is safe
// on untrusted input.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

#include "vxp/formats/codec.h"
#include "vxp/formats/lod_points.h"

namespace vxp {

class PackageReader;
class PackageWriter;

// Cells of the point's level per unit of q: half the cell diagonal over 127.
inline constexpr double kSurfaceOffsetUnit = 0.86602540378443864676 / 127.0;

// The header of the section's raw bytes (32 bytes, SPEC.md).
struct SurfaceOffsetsHeader {
  std::uint32_t level;
  std::uint32_t reserved0;        // 0
  std::uint64_t point_count;      // equals the TOC's item_count and lod_points[level]'s
  std::uint64_t points_checksum;  // the TOC checksum of the lod_points[level] these offsets belong to
  std::uint64_t reserved1;        // 0
};
static_assert(sizeof(SurfaceOffsetsHeader) == 32);

// d (cells) to q: rounded to nearest, clamped to -127..127 (NaN gives 0).
std::int8_t quantize_surface_offset(double cells);
inline double surface_offset_cells(std::int8_t q) { return q * kSurfaceOffsetUnit; }
// The foot point c + d n of a point of its level, in that level's cell units (the cell spans [x, x+1) ...).
glm::dvec3 surface_point(const PointRecord& record, std::int8_t q);

// The raw bytes of surface_offsets[level].
std::vector<std::byte> encode_surface_offsets(std::span<const std::int8_t> offsets, std::uint32_t level,
                                              std::uint64_t points_checksum);
// Appends surface_offsets[level] (optional: a 2.0 reader skips it), zstd-compressed unless `codec` says none.
void write_surface_offsets(PackageWriter& writer, std::uint32_t level, std::span<const std::int8_t> offsets,
                           std::uint64_t points_checksum, pkg::Codec codec = pkg::Codec::zstd);

// Decodes raw bytes of `count` offsets of `level`. Throws vxp::Error (bad_input) naming `where` for a header
// that disagrees (level, count, reserved fields), a wrong size, or a value of -128.
std::vector<std::int8_t> decode_surface_offsets(std::span<const std::byte> raw, std::uint64_t count,
                                                std::uint32_t level, const std::string& where);

// The offsets of lod_points[level], or an empty vector when the package has none for that level or they are
// stale (see above). Throws vxp::Error (bad_input) when the section is there but damaged.
std::vector<std::int8_t> read_surface_offsets(const PackageReader& reader, std::uint32_t level);

// A level as the runtime uses it: the point records and, beside them, the surface offsets (empty where the
// package has none: a 2.0 package, or a level without them).
struct LodLevel {
  std::vector<PointRecord> records;
  std::vector<std::int8_t> surface_offsets;
};
LodLevel read_lod_level(const PackageReader& reader, std::uint32_t level);

// inspect --verify: surface_offsets[level], if present, decodes, holds one offset per point of lod_points[level]
// and belongs to those very points (not stale). Throws vxp::Error (bad_input) naming the section. Returns the
// number of offsets checked.
std::uint64_t verify_surface_offsets(const PackageReader& reader, std::uint32_t level);

}  // namespace vxp
