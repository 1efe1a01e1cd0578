#include "tools/lookup/bake_lookup.h"

#include <algorithm>
#include <vector>

#include "tools/common/interrupt.h"
#include "tools/common/package_update.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/package_reader.h"
#include "vxp/version.h"

namespace vxp {

nlohmann::json bake_lookup_record(const LookupOptions& options) {
  return {{"version", VXP_VERSION_STRING},
          {"parameters",
           {{"page_size", options.page_size},
            {"block_size", options.block_size},
            {"codec", pkg::codec_name(options.codec)}}}};
}

nlohmann::json run_bake_lookup(const std::filesystem::path& package, const LookupOptions& options) {
  check_lookup_options(options);
  const std::vector<pkg::SectionKind> owned = {pkg::SectionKind::page_directory, pkg::SectionKind::lookup_pages,
                                               pkg::SectionKind::coarse_occupancy};
  Metadata metadata;
  std::vector<LookupLevelBuilder> levels;
  {
    const PackageReader reader(package);
    metadata = read_metadata(reader);
    const auto point_levels = reader.levels(pkg::SectionKind::lod_points);
    if (point_levels.empty())
      throw_bad_input(package, "lod_points", "the package has no points to bake (run extract-lod-points first)");
    for (std::uint32_t level : point_levels) {
      throw_if_interrupted();
      LookupLevelBuilder& builder = levels.emplace_back(level, options);
      for (const PointRecord& p : read_lod_points(reader, level)) builder.append(morton_code(p.x, p.y, p.z));
    }
  }
  metadata.stages["bake-lookup"] = bake_lookup_record(options);
  const auto toc = update_package(package, metadata, owned, [&](PackageWriter& w) {
    for (auto& level : levels) level.write(w);
  });
  return {{"stage", "bake-lookup"}, {"sections", section_sizes(toc, owned)}};
}

}  // namespace vxp
