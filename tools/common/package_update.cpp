#include "package_update.h"

#include <algorithm>
#include <optional>

#include "vxp/formats/error.h"

namespace vxp {

std::vector<SectionInfo> update_package(const std::filesystem::path& package, Metadata metadata,
                                        const std::vector<pkg::SectionKind>& replaced,
                                        const std::function<void(PackageWriter&)>& write) {
  std::optional<PackageReader> existing;
  if (std::filesystem::exists(package)) {
    existing.emplace(package);
    const Metadata old = read_metadata(*existing);
    if (old.grid.finest_level != metadata.grid.finest_level || old.grid.origin != metadata.grid.origin ||
        old.grid.voxel_size != metadata.grid.voxel_size)
      throw_bad_input(package, "metadata",
                      "the package was made from another voxel grid (level, origin or voxel size "
                      "differ); write to a new package");
    for (auto& [stage, record] : old.stages.items())
      if (!metadata.stages.contains(stage)) metadata.stages[stage] = record;
  }
  PackageWriter writer(package);
  if (existing)
    writer.copy_from(*existing, [&](const SectionInfo& s) {
      return s.kind != pkg::SectionKind::metadata &&
             std::find(replaced.begin(), replaced.end(), s.kind) == replaced.end();
    });
  write_metadata(writer, metadata);
  write(writer);
  return writer.commit();
}

nlohmann::json section_sizes(const std::vector<SectionInfo>& toc, const std::vector<pkg::SectionKind>& kinds) {
  nlohmann::json out = nlohmann::json::object();
  for (const auto& s : toc)
    if (std::find(kinds.begin(), kinds.end(), s.kind) != kinds.end()) out[s.label()] = s.stored_size;
  return out;
}

nlohmann::json sections_of(const std::filesystem::path& package, const std::vector<pkg::SectionKind>& kinds) {
  return section_sizes(PackageReader(package).sections(), kinds);
}

}  // namespace vxp
