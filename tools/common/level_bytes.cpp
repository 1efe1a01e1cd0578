#include "level_bytes.h"

#include <cstdint>
#include <map>
#include <string>

#include "vxp/formats/package_layout.h"

namespace vxp {

nlohmann::json level_bytes(std::span<const SectionInfo> sections) {
  std::map<std::uint32_t, nlohmann::json> levels;
  for (const auto& s : sections) {
    if (s.level == pkg::kNoLevel || s.kind == pkg::SectionKind::textures) continue;
    const auto name = pkg::section_kind_name(s.kind);
    const std::string kind =
        name.empty() ? "unknown(" + std::to_string(static_cast<std::uint32_t>(s.kind)) + ")" : std::string(name);
    auto& level = levels[s.level];
    level["level"] = s.level;
    level["sections"][kind] = s.stored_size;
    if (s.kind == pkg::SectionKind::lod_points) level["voxels"] = s.item_count;
    if (s.kind == pkg::SectionKind::page_directory) level["pages"] = s.item_count;
  }
  nlohmann::json out = nlohmann::json::array();
  for (auto& [index, level] : levels) {
    if (level.value("voxels", std::uint64_t(0)) > 0) {
      const double voxels = level["voxels"].get<double>();
      double total = 0;
      for (auto& [kind, bytes] : level["sections"].items()) {
        level["bytes_per_voxel"][kind] = bytes.get<double>() / voxels;
        total += bytes.get<double>();
      }
      level["bytes_per_voxel"]["total"] = total / voxels;
    }
    out.push_back(level);
  }
  return out;
}

}  // namespace vxp
