#include "package_stages.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <optional>

#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"
#include "vxp/version.h"

namespace vxp {

namespace {

// Rewrites `package` (or creates it) with `metadata` merged into what the package already records, every
// section not of a `replaced` kind kept byte for byte, and the sections `write` adds.
void update_package(const std::filesystem::path& package, Metadata metadata,
                    const std::vector<pkg::SectionKind>& replaced, const std::function<void(PackageWriter&)>& write) {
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
  writer.commit();
}

nlohmann::json sections_of(const std::filesystem::path& package, const std::vector<pkg::SectionKind>& kinds) {
  nlohmann::json out = nlohmann::json::object();
  const PackageReader reader(package);
  for (const auto& s : reader.sections())
    if (std::find(kinds.begin(), kinds.end(), s.kind) != kinds.end()) out[s.label()] = s.stored_size;
  return out;
}

nlohmann::json lod_points_record(pkg::Codec codec, unsigned normal_bits) {
  return {{"version", VXP_VERSION_STRING},
          {"parameters", {{"codec", pkg::codec_name(codec)}, {"normal_bits", normal_bits}}}};
}

}  // namespace

std::vector<FinestVoxel> finest_voxels(const VoxelGridSet& grids) {
  std::vector<FinestVoxel> out;
  out.reserve(grids.surface->activeVoxelCount());
  auto normal = grids.normal->getConstAccessor();
  auto uv = grids.uv->getConstAccessor();
  auto albedo = grids.albedo->getConstAccessor();
  auto material = grids.material->getConstAccessor();
  for (auto it = grids.surface->cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    FinestVoxel v;
    v.cell = {static_cast<std::uint32_t>(c.x()), static_cast<std::uint32_t>(c.y()), static_cast<std::uint32_t>(c.z())};
    const auto n = normal.getValue(c), t = uv.getValue(c), a = albedo.getValue(c);
    v.normal = {n.x(), n.y(), n.z()};
    v.uv = {t.x(), t.y()};
    v.albedo = {a.x(), a.y(), a.z()};
    v.material = static_cast<std::uint16_t>(std::clamp(material.getValue(c), 0, 65535));
    out.push_back(v);
  }
  return out;
}

Metadata package_metadata(const VoxelGridSet& grids) {
  Metadata m;
  m.source_file = grids.source;
  m.bounds_min = grids.bounds_min;
  m.bounds_max = grids.bounds_max;
  m.grid = grids.grid;
  m.stages["voxelize"] = {{"version", VXP_VERSION_STRING}, {"parameters", grids.parameters}};
  return m;
}

SparseVoxelOctree octree_of(const VoxelGridSet& grids) {
  return build_svo(finest_voxels(grids), grids.grid.finest_level);
}

nlohmann::json run_build_svo(const SparseVoxelOctree& svo, Metadata metadata, const std::filesystem::path& package) {
  metadata.stages["build-svo"] = {{"version", VXP_VERSION_STRING}, {"parameters", {{"codec", "zstd"}}}};
  update_package(package, metadata, {pkg::SectionKind::svo_nodes}, [&](PackageWriter& w) { write_svo_nodes(w, svo); });
  return {{"stage", "build-svo"}, {"sections", sections_of(package, {pkg::SectionKind::svo_nodes})}};
}

nlohmann::json run_extract_lod_points(const SparseVoxelOctree& svo, Metadata metadata, pkg::Codec codec,
                                      const std::filesystem::path& package, unsigned normal_bits) {
  metadata.stages["extract-lod-points"] = lod_points_record(codec, normal_bits);
  update_package(package, metadata, {pkg::SectionKind::lod_points},
                 [&](PackageWriter& w) { write_lod_points(w, svo, codec, normal_bits); });
  return {{"stage", "extract-lod-points"}, {"sections", sections_of(package, {pkg::SectionKind::lod_points})}};
}

nlohmann::json run_bake_lookup(const std::filesystem::path& package, const LookupOptions& options) {
  const std::vector<pkg::SectionKind> owned = {pkg::SectionKind::page_directory, pkg::SectionKind::lookup_pages,
                                               pkg::SectionKind::coarse_occupancy};
  Metadata metadata;
  std::vector<std::vector<PointRecord>> levels;
  {
    const PackageReader reader(package);
    metadata = read_metadata(reader);
    const auto point_levels = reader.levels(pkg::SectionKind::lod_points);
    if (point_levels.empty())
      throw_bad_input(package, "lod_points", "the package has no points to bake (run extract-lod-points first)");
    for (std::uint32_t level : point_levels) {
      levels.resize(std::max<std::size_t>(levels.size(), level + 1));
      levels[level] = read_lod_points(reader, level);
    }
  }
  metadata.stages["bake-lookup"] = {{"version", VXP_VERSION_STRING},
                                    {"parameters",
                                     {{"page_size", options.page_size},
                                      {"block_size", options.block_size},
                                      {"codec", pkg::codec_name(options.codec)}}}};
  update_package(package, metadata, owned, [&](PackageWriter& w) {
    for (std::uint32_t level = 0; level < levels.size(); ++level)
      if (!levels[level].empty()) write_lookup_level(w, level, levels[level], options);
  });
  return {{"stage", "bake-lookup"}, {"sections", sections_of(package, owned)}};
}

nlohmann::json write_converted_package(const SparseVoxelOctree& svo, Metadata metadata, const ConvertOptions& options,
                                       const std::filesystem::path& package) {
  const std::string version = VXP_VERSION_STRING;
  metadata.stages["build-svo"] = {{"version", version}, {"parameters", {{"codec", "zstd"}}}};
  metadata.stages["extract-lod-points"] = lod_points_record(options.points_codec, options.normal_bits);
  metadata.stages["bake-lookup"] = {{"version", version},
                                    {"parameters",
                                     {{"page_size", options.lookup.page_size},
                                      {"block_size", options.lookup.block_size},
                                      {"codec", pkg::codec_name(options.lookup.codec)}}}};
  nlohmann::json stages = nlohmann::json::array();
  auto timed = [&](const char* name, const std::function<void()>& work) {
    const auto start = std::chrono::steady_clock::now();
    work();
    stages.push_back({{"stage", name},
                      {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()},
                      {"peak_rss_bytes_after", peak_rss_bytes()}});
  };
  PackageWriter writer(package);
  timed("build-svo", [&] { write_svo_nodes(writer, svo); });
  timed("extract-lod-points", [&] { write_lod_points(writer, svo, options.points_codec, options.normal_bits); });
  timed("bake-lookup", [&] {
    for (std::uint32_t level = 0; level <= svo.finest_level; ++level)
      write_lookup_level(writer, level, lod_point_records(svo.levels[level]), options.lookup);
  });
  timed("simplify-proxy", [&] {
    std::vector<std::span<const std::uint64_t>> cells;
    for (const auto& level : svo.levels) cells.push_back(level.codes);
    metadata.stages["simplify-proxy"] = write_proxy_sections(writer, cells, options.proxy);
  });
  write_metadata(writer, metadata);
  writer.commit();
  return stages;
}

}  // namespace vxp
