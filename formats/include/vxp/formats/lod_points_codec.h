// The lod_points section at rest (SPEC.md, "lod_points"): the records of one level without their cells,
// which the level's occupancy code implies (the k-th record sits at the k-th cell in Morton order), and
// with each attribute as byte planes of deltas along Morton order, so that zstd sees long runs of small,
// alike bytes. Dragon level 11: 20 bytes a record in memory, about 2.5 at rest (12-bit normals).
//
// Decoding yields exactly the PointRecords the GPU reads; the runtime never sees the at-rest layout.
// The decoder is safe on untrusted input.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "vxp/formats/byte_buffer.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/occupancy_code.h"

namespace vxp {

class PackageReader;

// The header of the section's raw bytes (32 bytes, SPEC.md).
struct LodPointsHeader {
  std::uint32_t level;
  std::uint32_t normal_bits;  // bits per octahedral component at rest, kMinNormalBits..16
  std::uint64_t point_count;
  std::uint64_t cells_bytes;  // bytes of the occupancy code that follows the header
  std::uint64_t reserved;     // 0
};
static_assert(sizeof(LodPointsHeader) == 32);

// Normals at rest: 12 bits per octahedral component keep every normal within 0.065 degrees (shading a
// normal that far off changes a Lambert term by at most 0.0011, a third of an 8-bit step) for a third
// fewer bytes than 16 bits; 16 keeps the records' snorm16 exactly.
inline constexpr unsigned kDefaultNormalBits = 12;
inline constexpr unsigned kMinNormalBits = 8;
// The largest angle between a unit normal and its record after encoding at `normal_bits` and decoding
// (SPEC.md's table; tests/formats/lod_points_codec_test.cpp measures it).
double normal_max_error_degrees(unsigned normal_bits);

// The packed normal a reader decodes from `packed` stored at `normal_bits` (the octahedral snorm16 pair after
// rounding to normal_bits and back): what the renderer shades with, and what a surface offset is measured along.
std::uint32_t normal_at_rest(std::uint32_t packed, unsigned normal_bits);

// lod_points[level] built one point at a time, for points that arrive in Morton order (a level streamed tile by
// tile): the occupancy code grows depth by depth and each attribute plane by one delta, so nothing but the
// section's own bytes is held (14 bytes a point plus the code). The raw bytes are the same as
// encode_lod_points of the same records.
class LodPointsEncoder {
 public:
  // Throws vxp::Error (usage) for a level above 16 or normal_bits out of range.
  LodPointsEncoder(std::uint32_t level, unsigned normal_bits = kDefaultNormalBits);
  // Throws vxp::Error (usage) for a point outside the level's grid or not after the previous one in Morton
  // order. `code` is the point's Morton code (given, since the caller has it).
  void append(std::uint64_t code, const PointRecord& record);
  // A run of points at once (the same checks, the planes grown once).
  void append(std::span<const std::uint64_t> codes, std::span<const PointRecord> records);
  void append(const PointRecord& record) { append(morton_code(record.x, record.y, record.z), record); }
  std::uint64_t count() const { return cells_.count(); }
  std::uint32_t level() const { return level_; }
  unsigned normal_bits() const { return normal_bits_; }
  // The section's raw bytes, in order, as pieces (header, the occupancy code depth by depth, the 14 planes):
  // valid while the encoder lives. Concatenated they are the raw section.
  std::vector<std::span<const std::byte>> raw_pieces();
  std::uint64_t raw_size() const;

 private:
  std::uint32_t level_;
  unsigned normal_bits_;
  OccupancyEncoder cells_;
  LodPointsHeader header_{};
  ByteBuffer planes_[14];
  PointRecord previous_{};
  std::uint64_t previous_code_ = 0;
  std::int32_t previous_q_[2] = {0, 0};
};

// The raw bytes of lod_points[level] for `records` (cells inside the level's grid, strictly increasing in
// Morton order). Normals are rounded to `normal_bits`; every other field is kept exactly. Throws
// vxp::Error (usage) for records out of order or outside the grid, or normal_bits out of range.
std::vector<std::byte> encode_lod_points(std::span<const PointRecord> records, std::uint32_t level,
                                         unsigned normal_bits = kDefaultNormalBits);

// The header of raw lod_points bytes, checked for size and reserved fields only. Throws vxp::Error
// (bad_input) naming `where`.
LodPointsHeader lod_points_header(std::span<const std::byte> raw, const std::string& where);

// Decodes raw lod_points bytes (after the section codec) into `count` records of `level` (the TOC's item
// count and level). Throws vxp::Error (bad_input) naming `where` for any inconsistency: header against the
// TOC, sizes, the occupancy code, a normal outside the octahedral square.
std::vector<PointRecord> decode_lod_points(std::span<const std::byte> raw, std::uint64_t count, std::uint32_t level,
                                           const std::string& where);

// Reads and decodes lod_points[level] of a package (checksum verified). Throws vxp::Error (bad_input) when
// the section is missing or does not decode.
std::vector<PointRecord> read_lod_points(const PackageReader& reader, std::uint32_t level);

}  // namespace vxp
