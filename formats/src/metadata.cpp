#include "vxp/formats/metadata.h"

#include <cmath>

#include "vxp/formats/error.h"
#include "vxp/formats/package_layout.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

namespace vxp {

std::array<double, 3> GridTransform::object_to_voxel(const std::array<double, 3>& p) const {
  return {(p[0] - origin[0]) / voxel_size, (p[1] - origin[1]) / voxel_size, (p[2] - origin[2]) / voxel_size};
}

std::array<double, 3> GridTransform::voxel_to_object(const std::array<double, 3>& v) const {
  return {origin[0] + v[0] * voxel_size, origin[1] + v[1] * voxel_size, origin[2] + v[2] * voxel_size};
}

std::array<double, 3> GridTransform::normalized_to_object(const std::array<double, 3>& n) const {
  const double half = std::ldexp(1.0, static_cast<int>(finest_level)) * 0.5;
  return voxel_to_object({(n[0] + 1) * half, (n[1] + 1) * half, (n[2] + 1) * half});
}

std::array<double, 16> GridTransform::object_to_voxel_matrix() const {
  const double s = 1.0 / voxel_size;
  return {s, 0, 0, -origin[0] * s, 0, s, 0, -origin[1] * s, 0, 0, s, -origin[2] * s, 0, 0, 0, 1};
}

nlohmann::json to_json(const Metadata& m) {
  return {
      {"source", {{"file", m.source_file}, {"bounds_min", m.bounds_min}, {"bounds_max", m.bounds_max}}},
      {"grid",
       {{"finest_level", m.grid.finest_level},
        {"origin", m.grid.origin},
        {"voxel_size", m.grid.voxel_size},
        {"object_to_voxel", m.grid.object_to_voxel_matrix()},
        {"voxel_convention", "voxel (i,j,k) covers [i,i+1)x[j,j+1)x[k,k+1); v = (p - origin) / voxel_size"}}},
      {"stages", m.stages},
  };
}

namespace {

const nlohmann::json& field(const nlohmann::json& json, const char* name, const std::string& where,
                            const char* parent) {
  if (!json.is_object() || !json.contains(name))
    throw Error(ErrorKind::bad_input, where + ": metadata has no field '" + parent + name + "'");
  return json.at(name);
}

std::array<double, 3> vec3(const nlohmann::json& json, const char* name, const std::string& where, const char* parent) {
  const auto& v = field(json, name, where, parent);
  if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number() ||
      !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()) || !std::isfinite(v[2].get<double>()))
    throw Error(ErrorKind::bad_input,
                where + ": metadata field '" + std::string(parent) + name + "' is not 3 finite numbers");
  return {v[0].get<double>(), v[1].get<double>(), v[2].get<double>()};
}

}  // namespace

Metadata metadata_from_json(const nlohmann::json& json, const std::string& where) {
  Metadata m;
  const auto& source = field(json, "source", where, "");
  const auto& file = field(source, "file", where, "source.");
  if (!file.is_string()) throw Error(ErrorKind::bad_input, where + ": metadata field 'source.file' is not a string");
  m.source_file = file.get<std::string>();
  m.bounds_min = vec3(source, "bounds_min", where, "source.");
  m.bounds_max = vec3(source, "bounds_max", where, "source.");
  const auto& grid = field(json, "grid", where, "");
  const auto& level = field(grid, "finest_level", where, "grid.");
  if (!level.is_number_unsigned() || level.get<std::uint64_t>() > pkg::kMaxLevel)
    throw Error(ErrorKind::bad_input,
                where + ": metadata field 'grid.finest_level' is not a level in 0.." + std::to_string(pkg::kMaxLevel));
  m.grid.finest_level = level.get<std::uint32_t>();
  m.grid.origin = vec3(grid, "origin", where, "grid.");
  const auto& size = field(grid, "voxel_size", where, "grid.");
  if (!size.is_number() || !(size.get<double>() > 0) || !std::isfinite(size.get<double>()))
    throw Error(ErrorKind::bad_input, where + ": metadata field 'grid.voxel_size' is not a positive number");
  m.grid.voxel_size = size.get<double>();
  if (json.contains("stages")) {
    if (!json.at("stages").is_object())
      throw Error(ErrorKind::bad_input, where + ": metadata field 'stages' is not an object");
    m.stages = json.at("stages");
  }
  return m;
}

Metadata read_metadata(const PackageReader& reader) {
  const SectionInfo* section = reader.find(pkg::SectionKind::metadata);
  if (!section) throw_bad_input(reader.path(), "metadata", "the package has no metadata section");
  auto bytes = reader.read(*section);
  // Deep nesting is refused while parsing: copying or printing a document nested a million levels deep
  // recurses once per level and overflows the stack.
  bool too_deep = false;
  const auto limit_depth = [&](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
    too_deep |= depth > kMaxMetadataDepth;
    return !too_deep;
  };
  auto json = nlohmann::json::parse(reinterpret_cast<const char*>(bytes.data()),
                                    reinterpret_cast<const char*>(bytes.data()) + bytes.size(), limit_depth, false);
  if (too_deep)
    throw_bad_input(reader.path(), "metadata",
                    "JSON nested deeper than " + std::to_string(kMaxMetadataDepth) + " levels");
  if (json.is_discarded()) throw_bad_input(reader.path(), "metadata", "not valid JSON");
  return metadata_from_json(json, reader.where(*section));
}

void write_metadata(PackageWriter& writer, const Metadata& metadata) {
  const std::string text = to_json(metadata).dump(2);
  writer.add(pkg::SectionKind::metadata, pkg::kNoLevel, std::as_bytes(std::span(text)),
             {.codec = pkg::Codec::none, .item_count = 0});
}

}  // namespace vxp
