// The byte layout of a .vxp package, format 2.2. formats/SPEC.md is the normative text; the constants
// and structs here follow it field by field. All integers are little-endian.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace vxp::pkg {

inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'V', 'X', 'P', '\r', '\n', 0x1A, '\n'};
// 2.0 stores lod_points and lookup pages compactly (SPEC.md, "Version history"); 1.x packages are refused.
// 2.1 adds the optional surface_offsets sections, which a 2.0 reader skips; 2.2 specifies the materials section
// (vxp/formats/materials.h), reserved before, which a 2.1 reader copies.
inline constexpr std::uint16_t kFormatMajor = 2;
inline constexpr std::uint16_t kFormatMinor = 2;

inline constexpr std::uint64_t kHeaderSize = 64;
inline constexpr std::uint64_t kTocEntrySize = 64;
// Every section and the TOC start at a multiple of this, so a section can be used in place from an mmap
// (64 bytes covers a cache line and any GPU buffer alignment a driver asks for of a mapped upload).
inline constexpr std::uint64_t kSectionAlignment = 64;

// A zstd frame cannot expand more than this (an RLE block: 4 stored bytes for 128 KiB); a TOC entry that
// claims more is rejected before anything is allocated.
inline constexpr std::uint64_t kMaxZstdRatio = 32768;

enum class SectionKind : std::uint32_t {
  metadata = 1,           // JSON, UTF-8: source, bounds, object->voxel transform, stage parameters
  svo_nodes = 2,          // per level: sparse voxel octree nodes
  lod_points = 3,         // per level: the voxel point cloud (lod_points_codec.h)
  page_directory = 4,     // per level: page coordinate -> bytes in lookup_pages, points of the page
  lookup_pages = 5,       // per level: lookup table pages, each compressed on its own
  proxy_mesh = 6,         // the enclosing proxy in normalized object space [-1,1]^3
  materials = 7,          // JSON: the material table (2.2, optional; vxp/formats/materials.h)
  textures = 8,           // per texture: an encoded image
  coarse_occupancy = 9,   // per level: non-empty pages and blocks, for empty-space skipping
  surface_offsets = 10,   // per level, optional (2.1): where the surface lies in each point's cell
  level_proxy_mesh = 11,  // per level, optional (2.1): the proxy that encloses that level's cells
};

enum class Codec : std::uint32_t { none = 0, zstd = 1, draco = 2 };

// The level field of sections that belong to no level (metadata, proxy, materials).
inline constexpr std::uint32_t kNoLevel = 0xFFFFFFFFu;
// The finest level a package can hold: point records store cells in 16 bits per axis.
inline constexpr std::uint32_t kMaxLevel = 16;
// textures sections use the level field as the texture index.
inline constexpr std::uint32_t kMaxTextures = 65536;

// TOC entry flag: a reader that does not know this section's kind must refuse the package.
inline constexpr std::uint32_t kSectionRequired = 1u << 0;

// One table-of-contents entry as it is on disk (64 bytes).
struct TocEntry {
  std::uint32_t kind;
  std::uint32_t level;
  std::uint64_t offset;       // from the start of the file, a multiple of kSectionAlignment
  std::uint64_t stored_size;  // bytes in the file
  std::uint64_t raw_size;     // bytes after decoding
  std::uint32_t codec;
  std::uint32_t flags;
  std::uint64_t checksum;    // XXH3-64 (seed 0) of the stored bytes
  std::uint64_t item_count;  // points, pages, nodes, triangles... as the kind defines; 0 if none
  std::uint64_t reserved;    // 0
};
static_assert(sizeof(TocEntry) == kTocEntrySize);

// The fixed header at offset 0 (64 bytes).
struct Header {
  std::array<std::uint8_t, 8> magic;
  std::uint16_t major;
  std::uint16_t minor;
  std::uint32_t flags;  // 0 in format 2.0
  std::uint64_t toc_offset;
  std::uint64_t toc_count;
  std::uint32_t toc_entry_size;
  std::uint32_t reserved;
  std::uint64_t file_size;
  std::uint64_t toc_checksum;     // XXH3-64 of the toc_count * toc_entry_size TOC bytes
  std::uint64_t header_checksum;  // XXH3-64 of header bytes 0..55
};
static_assert(sizeof(Header) == kHeaderSize);

std::string_view section_kind_name(SectionKind kind);  // "metadata", "lod_points", ...; "" if unknown
std::optional<SectionKind> section_kind_from_name(std::string_view name);
bool is_known_kind(std::uint32_t kind);
bool is_per_level(SectionKind kind);
// metadata and lookup_pages are stored as they are (lookup pages are encoded one by one inside the
// section); draco is for lod_points only; every other kind takes none or zstd.
bool codec_allowed(SectionKind kind, Codec codec);
std::string_view codec_name(Codec codec);  // "none", "zstd", "draco"; "" if unknown
std::optional<Codec> codec_from_name(std::string_view name);

// "lod_points[9]" or "metadata": how messages and `inspect` name a section.
std::string section_label(std::uint32_t kind, std::uint32_t level);

constexpr std::uint64_t align_up(std::uint64_t value, std::uint64_t alignment) {
  return (value + alignment - 1) / alignment * alignment;
}

}  // namespace vxp::pkg
