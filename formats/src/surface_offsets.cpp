#include "vxp/formats/surface_offsets.h"

#include <cmath>
#include <cstring>

#include "vxp/formats/error.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

namespace vxp {

std::int8_t quantize_surface_offset(double cells) {
  if (!(cells == cells)) return 0;
  const double q = std::round(cells / kSurfaceOffsetUnit);
  return static_cast<std::int8_t>(std::clamp(q, -127.0, 127.0));
}

glm::dvec3 surface_point(const PointRecord& r, std::int8_t q) {
  const glm::dvec3 n(decode_octahedral(r.normal));
  return glm::dvec3(r.x + 0.5, r.y + 0.5, r.z + 0.5) + surface_offset_cells(q) * n;
}

std::vector<std::byte> encode_surface_offsets(std::span<const std::int8_t> offsets, std::uint32_t level,
                                              std::uint64_t points_checksum) {
  const SurfaceOffsetsHeader header{level, 0, offsets.size(), points_checksum, 0};
  std::vector<std::byte> raw(sizeof header + offsets.size());
  std::memcpy(raw.data(), &header, sizeof header);
  if (!offsets.empty()) std::memcpy(raw.data() + sizeof header, offsets.data(), offsets.size());
  return raw;
}

void write_surface_offsets(PackageWriter& writer, std::uint32_t level, std::span<const std::int8_t> offsets,
                           std::uint64_t points_checksum, pkg::Codec codec) {
  writer.add(pkg::SectionKind::surface_offsets, level, encode_surface_offsets(offsets, level, points_checksum),
             {.codec = codec, .item_count = offsets.size(), .flags = 0});
}

namespace {

SurfaceOffsetsHeader header_of(std::span<const std::byte> raw, const std::string& where) {
  SurfaceOffsetsHeader header{};
  if (raw.size() < sizeof header)
    throw Error(ErrorKind::bad_input, where + ": " + std::to_string(raw.size()) + " bytes, shorter than the " +
                                          std::to_string(sizeof header) + "-byte header");
  std::memcpy(&header, raw.data(), sizeof header);
  if (header.reserved0 != 0 || header.reserved1 != 0)
    throw Error(ErrorKind::bad_input, where + ": reserved header field is not 0");
  return header;
}

}  // namespace

std::vector<std::int8_t> decode_surface_offsets(std::span<const std::byte> raw, std::uint64_t count,
                                                std::uint32_t level, const std::string& where) {
  const SurfaceOffsetsHeader header = header_of(raw, where);
  const auto fail = [&](const std::string& what) { throw Error(ErrorKind::bad_input, where + ": " + what); };
  if (header.level != level)
    fail("header says level " + std::to_string(header.level) + ", the TOC " + std::to_string(level));
  if (header.point_count != count)
    fail("header says " + std::to_string(header.point_count) + " offsets, the TOC " + std::to_string(count));
  if (raw.size() - sizeof header != count)
    fail(std::to_string(raw.size()) + " bytes are not a header and " + std::to_string(count) + " offsets");
  std::vector<std::int8_t> out(count);
  if (count) std::memcpy(out.data(), raw.data() + sizeof header, count);
  for (std::size_t i = 0; i < out.size(); ++i)
    if (out[i] == -128) fail("offset " + std::to_string(i) + " is -128 (offsets are -127 .. 127)");
  return out;
}

namespace {

// The offsets of a level with the lod_points section they must belong to, or nothing (absent).
struct Found {
  const SectionInfo* offsets = nullptr;
  const SectionInfo* points = nullptr;
};

Found find_offsets(const PackageReader& reader, std::uint32_t level) {
  Found f;
  f.offsets = reader.find(pkg::SectionKind::surface_offsets, level);
  f.points = reader.find(pkg::SectionKind::lod_points, level);
  return f;
}

std::uint64_t recorded_checksum(const PackageReader& reader, const SectionInfo& offsets) {
  const auto raw = reader.read(offsets);
  return header_of(raw, reader.where(offsets)).points_checksum;
}

}  // namespace

std::vector<std::int8_t> read_surface_offsets(const PackageReader& reader, std::uint32_t level) {
  const Found f = find_offsets(reader, level);
  if (!f.offsets || !f.points) return {};
  const auto raw = reader.read(*f.offsets);
  const std::string where = reader.where(*f.offsets);
  if (header_of(raw, where).points_checksum != f.points->checksum) return {};  // stale
  if (f.offsets->item_count != f.points->item_count)
    throw Error(ErrorKind::bad_input, where + ": " + std::to_string(f.offsets->item_count) + " offsets for " +
                                          std::to_string(f.points->item_count) + " points");
  return decode_surface_offsets(raw, f.offsets->item_count, level, where);
}

LodLevel read_lod_level(const PackageReader& reader, std::uint32_t level) {
  LodLevel out;
  out.records = read_lod_points(reader, level);
  out.surface_offsets = read_surface_offsets(reader, level);
  return out;
}

std::uint64_t verify_surface_offsets(const PackageReader& reader, std::uint32_t level) {
  const Found f = find_offsets(reader, level);
  if (!f.offsets) return 0;
  const std::string where = reader.where(*f.offsets);
  if (!f.points) throw Error(ErrorKind::bad_input, where + ": no lod_points at its level");
  if (recorded_checksum(reader, *f.offsets) != f.points->checksum)
    throw Error(ErrorKind::bad_input, where + ": made for other points than lod_points[" + std::to_string(level) +
                                          "] holds (stale: the points were rewritten by a tool that does not "
                                          "know offsets)");
  if (f.offsets->item_count != f.points->item_count)
    throw Error(ErrorKind::bad_input, where + ": " + std::to_string(f.offsets->item_count) + " offsets for the " +
                                          std::to_string(f.points->item_count) + " points of lod_points[" +
                                          std::to_string(level) + "]");
  return decode_surface_offsets(reader.read(*f.offsets), f.offsets->item_count, level, where).size();
}

}  // namespace vxp
