#include "proxy_stage.h"

#include <algorithm>

#include "level_occupancy.h"
#include "level_proxies.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/occupancy_code.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/proxy_mesh.h"

namespace vxp {

std::vector<std::uint64_t> read_level_cells(const PackageReader& reader, std::uint32_t level) {
  const SectionInfo* section = reader.find(pkg::SectionKind::lod_points, level);
  if (!section) throw_bad_input(reader.path(), "lod_points", "no level " + std::to_string(level));
  const std::vector<std::byte> raw = reader.read(*section);
  const std::string where = reader.where(*section);
  const LodPointsHeader header = lod_points_header(raw, where);
  if (header.cells_bytes > raw.size() - sizeof(LodPointsHeader))
    throw Error(ErrorKind::bad_input, where + ": the occupancy code runs past the section");
  const auto* code = reinterpret_cast<const std::uint8_t*>(raw.data() + sizeof(LodPointsHeader));
  return decode_occupancy(std::span(code, header.cells_bytes), 3 * level, section->item_count, where);
}

std::vector<LevelProxy> build_proxies_from_finest(std::vector<std::uint64_t> finest_codes, std::uint32_t finest_level,
                                                  const ProxyOptions& options) {
  std::vector<std::vector<std::uint64_t>> cells(finest_level + 1);
  cells.back() = std::move(finest_codes);
  for (std::uint32_t l = finest_level; l-- > 0;) cells[l] = parent_codes(cells[l + 1]);
  const std::vector<std::span<const std::uint64_t>> spans(cells.begin(), cells.end());
  return build_level_proxies(spans, options);
}

void add_proxy_sections(PackageWriter& writer, const std::vector<LevelProxy>& proxies, const ProxyOptions& options) {
  // Optional (no required flag): a 2.0 reader skips them and uses the whole object's proxy.
  for (const auto& p : proxies)
    writer.add(pkg::SectionKind::level_proxy_mesh, p.level, encode_proxy_mesh(p.mesh),
               {.item_count = p.mesh.triangles.size(), .flags = 0});
  const auto& whole = proxies[std::min<std::size_t>(options.proxy_level, proxies.size() - 1)].mesh;
  writer.add(pkg::SectionKind::proxy_mesh, pkg::kNoLevel, encode_proxy_mesh(whole),
             {.item_count = whole.triangles.size()});
}

nlohmann::json write_proxy_sections(PackageWriter& writer, std::span<const std::span<const std::uint64_t>> level_codes,
                                    const ProxyOptions& options) {
  const auto proxies = build_level_proxies(level_codes, options);
  add_proxy_sections(writer, proxies, options);
  return level_proxies_record(options, proxies);
}

nlohmann::json run_simplify_proxy(const std::filesystem::path& package, const ProxyOptions& options) {
  std::vector<LevelProxy> proxies;
  std::vector<SectionInfo> toc;
  {
    const PackageReader reader(package);
    Metadata metadata = read_metadata(reader);
    const auto levels = reader.levels(pkg::SectionKind::lod_points);
    if (levels.empty())
      throw_bad_input(package, "lod_points", "the package has no points to enclose (run extract-lod-points first)");
    proxies = build_proxies_from_finest(read_level_cells(reader, levels.back()), levels.back(), options);
    metadata.stages["simplify-proxy"] = level_proxies_record(options, proxies);
    // The package again, every section but the metadata and the proxies copied byte for byte.
    PackageWriter writer(package);
    writer.copy_from(reader, [](const SectionInfo& s) {
      return s.kind != pkg::SectionKind::metadata && s.kind != pkg::SectionKind::proxy_mesh &&
             s.kind != pkg::SectionKind::level_proxy_mesh;
    });
    write_metadata(writer, metadata);
    add_proxy_sections(writer, proxies, options);
    toc = writer.commit();
  }
  // The report comes from the table of contents the writer returns, not from reading the package again.
  nlohmann::json sections = nlohmann::json::object();
  for (const auto& s : toc)
    if (s.kind == pkg::SectionKind::proxy_mesh || s.kind == pkg::SectionKind::level_proxy_mesh)
      sections[s.label()] = s.stored_size;
  nlohmann::json levels = level_proxies_record(options, proxies)["result"]["levels"];
  for (std::size_t i = 0; i < proxies.size(); ++i) levels[i]["seconds"] = proxies[i].seconds;
  return {{"stage", "simplify-proxy"}, {"sections", std::move(sections)}, {"levels", std::move(levels)}};
}

}  // namespace vxp
