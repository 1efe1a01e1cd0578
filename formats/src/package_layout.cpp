#include "vxp/formats/package_layout.h"

#include <bit>

namespace vxp::pkg {

static_assert(std::endian::native == std::endian::little,
              "the package is little-endian and read in place; a big-endian port needs byte swaps");

namespace {
struct KindName {
  SectionKind kind;
  std::string_view name;
  bool per_level;
};
constexpr KindName kKinds[] = {
    {SectionKind::metadata, "metadata", false},
    {SectionKind::svo_nodes, "svo_nodes", true},
    {SectionKind::lod_points, "lod_points", true},
    {SectionKind::page_directory, "page_directory", true},
    {SectionKind::lookup_pages, "lookup_pages", true},
    {SectionKind::proxy_mesh, "proxy_mesh", false},
    {SectionKind::materials, "materials", false},
    {SectionKind::textures, "textures", true},
    {SectionKind::coarse_occupancy, "coarse_occupancy", true},
    {SectionKind::surface_offsets, "surface_offsets", true},
    {SectionKind::level_proxy_mesh, "level_proxy_mesh", true},
};
constexpr std::string_view kCodecs[] = {"none", "zstd", "draco"};
}  // namespace

std::string_view section_kind_name(SectionKind kind) {
  for (const auto& k : kKinds)
    if (k.kind == kind) return k.name;
  return {};
}

std::optional<SectionKind> section_kind_from_name(std::string_view name) {
  for (const auto& k : kKinds)
    if (k.name == name) return k.kind;
  return std::nullopt;
}

bool is_known_kind(std::uint32_t kind) { return !section_kind_name(static_cast<SectionKind>(kind)).empty(); }

bool is_per_level(SectionKind kind) {
  for (const auto& k : kKinds)
    if (k.kind == kind) return k.per_level;
  return false;
}

bool codec_allowed(SectionKind kind, Codec codec) {
  if (kind == SectionKind::metadata || kind == SectionKind::lookup_pages) return codec == Codec::none;
  if (codec == Codec::draco) return kind == SectionKind::lod_points;
  return codec == Codec::none || codec == Codec::zstd;
}

std::string_view codec_name(Codec codec) {
  auto index = static_cast<std::uint32_t>(codec);
  return index < std::size(kCodecs) ? kCodecs[index] : std::string_view{};
}

std::optional<Codec> codec_from_name(std::string_view name) {
  for (std::uint32_t i = 0; i < std::size(kCodecs); ++i)
    if (kCodecs[i] == name) return static_cast<Codec>(i);
  return std::nullopt;
}

std::string section_label(std::uint32_t kind, std::uint32_t level) {
  std::string_view name = section_kind_name(static_cast<SectionKind>(kind));
  std::string label = name.empty() ? "section of unknown kind " + std::to_string(kind) : std::string(name);
  if (level != kNoLevel) {
    label += '[';
    label += std::to_string(level);
    label += ']';
  }
  return label;
}

}  // namespace vxp::pkg
