#include "package_stages.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <chrono>
#include <functional>
#include <optional>

#include "tools/svo/level_sections.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/materials.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"
#include "vxp/version.h"

namespace vxp {

nlohmann::json lod_points_record(pkg::Codec codec, unsigned normal_bits) {
  return {{"version", VXP_VERSION_STRING},
          {"parameters", {{"codec", pkg::codec_name(codec)}, {"normal_bits", normal_bits}}}};
}

nlohmann::json build_svo_record() { return {{"version", VXP_VERSION_STRING}, {"parameters", {{"codec", "zstd"}}}}; }

std::vector<FinestVoxel> finest_voxels(const VoxelGridSet& grids) {
  std::vector<FinestVoxel> out;
  out.reserve(grids.surface->activeVoxelCount());
  auto normal = grids.normal->getConstAccessor();
  auto uv = grids.uv->getConstAccessor();
  auto albedo = grids.albedo->getConstAccessor();
  auto material = grids.material->getConstAccessor();
  // Files written before the centroid grid existed have none: their voxels' surface is at the centre.
  const openvdb::Vec3SGrid::Ptr no_centroid = openvdb::Vec3SGrid::create(openvdb::Vec3f(0.0f));
  auto centroid = (grids.centroid ? grids.centroid : no_centroid)->getConstAccessor();
  for (auto it = grids.surface->cbeginValueOn(); it; ++it) {
    const openvdb::Coord c = it.getCoord();
    FinestVoxel v;
    v.cell = {static_cast<std::uint32_t>(c.x()), static_cast<std::uint32_t>(c.y()), static_cast<std::uint32_t>(c.z())};
    const auto n = normal.getValue(c), t = uv.getValue(c), a = albedo.getValue(c);
    v.normal = {n.x(), n.y(), n.z()};
    v.uv = {t.x(), t.y()};
    v.albedo = {a.x(), a.y(), a.z()};
    v.material = static_cast<std::uint16_t>(std::clamp(material.getValue(c), 0, 65535));
    const auto f = centroid.getValue(c);
    v.centroid = {f.x(), f.y(), f.z()};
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
  metadata.stages["build-svo"] = build_svo_record();
  const auto toc = update_package(package, metadata, {pkg::SectionKind::svo_nodes},
                                  [&](PackageWriter& w) { write_svo_nodes(w, svo); });
  return {{"stage", "build-svo"}, {"sections", section_sizes(toc, {pkg::SectionKind::svo_nodes})}};
}

nlohmann::json run_extract_lod_points(const SparseVoxelOctree& svo, Metadata metadata, pkg::Codec codec,
                                      const std::filesystem::path& package, unsigned normal_bits,
                                      std::span<const MaterialParameters> materials) {
  const std::vector<pkg::SectionKind> owned = {pkg::SectionKind::lod_points, pkg::SectionKind::surface_offsets,
                                               pkg::SectionKind::materials};
  metadata.stages["extract-lod-points"] = lod_points_record(codec, normal_bits);
  const auto toc = update_package(package, metadata, owned, [&](PackageWriter& w) {
    write_lod_points(w, svo, codec, normal_bits);
    if (!materials.empty()) write_materials(w, materials);
  });
  return {{"stage", "extract-lod-points"}, {"sections", section_sizes(toc, owned)}};
}

nlohmann::json write_converted_package(const SparseVoxelOctree& svo, Metadata metadata, const ConvertOptions& options,
                                       const std::filesystem::path& package) {
  metadata.stages["build-svo"] = build_svo_record();
  metadata.stages["extract-lod-points"] = lod_points_record(options.points_codec, options.normal_bits);
  metadata.stages["bake-lookup"] = bake_lookup_record(options.lookup);
  nlohmann::json stages = nlohmann::json::array();
  auto timed = [&](const char* name, const std::function<void()>& work) {
    const auto start = std::chrono::steady_clock::now();
    work();
    stages.push_back({{"stage", name},
                      {"seconds", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()},
                      {"peak_rss_bytes_after", peak_rss_bytes()}});
  };
  LevelSectionsOptions sections_options;
  sections_options.points_codec = options.points_codec;
  sections_options.normal_bits = options.normal_bits;
  sections_options.lookup_options = options.lookup;
  LevelSections sections(svo.finest_level, sections_options);
  PackageWriter writer(package);
  timed("octree sections", [&] {
    append_octree(sections, svo, {.normal_bits = options.normal_bits});
    sections.write(writer);
    if (!options.materials.empty()) write_materials(writer, options.materials);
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
