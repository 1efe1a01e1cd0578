#include "vxp/formats/materials.h"

#include <cmath>
#include <cstring>

#include <nlohmann/json.hpp>

#include "vxp/formats/error.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_layout.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

namespace vxp {

namespace {

using nlohmann::json;

bool in_unit(float v) { return v >= 0.0f && v <= 1.0f; }
bool emissive_ok(float v) { return std::isfinite(v) && v >= 0.0f; }

// What is wrong with `m`'s parameters, or "" (encode and decode check the same ranges).
std::string range_problem(const MaterialParameters& m) {
  for (float c : m.base_color_factor)
    if (!in_unit(c)) return "'base_color_factor' is not 4 numbers in [0, 1]";
  if (!in_unit(m.metallic)) return "'metallic' is not a number in [0, 1]";
  if (!in_unit(m.roughness)) return "'roughness' is not a number in [0, 1]";
  for (float c : m.emissive)
    if (!emissive_ok(c)) return "'emissive' is not 3 finite numbers >= 0";
  return "";
}

template <std::size_t N>
bool read_numbers(const json& value, std::array<float, N>& out) {
  if (!value.is_array() || value.size() != N) return false;
  for (std::size_t i = 0; i < N; ++i) {
    if (!value[i].is_number()) return false;
    out[i] = value[i].get<float>();
  }
  return true;
}

}  // namespace

std::vector<std::byte> encode_materials(std::span<const MaterialParameters> materials) {
  if (materials.size() > kMaxMaterials)
    throw Error(ErrorKind::usage, std::to_string(materials.size()) + " materials: a package holds at most " +
                                      std::to_string(kMaxMaterials));
  json list = json::array();
  for (std::size_t i = 0; i < materials.size(); ++i) {
    const MaterialParameters& m = materials[i];
    if (const std::string problem = range_problem(m); !problem.empty())
      throw Error(ErrorKind::usage, "material " + std::to_string(i) + " (" + m.name + "): " + problem);
    list.push_back({{"name", m.name},
                    {"base_color_factor", m.base_color_factor},
                    {"metallic", m.metallic},
                    {"roughness", m.roughness},
                    {"emissive", m.emissive}});
  }
  const std::string text = json{{"materials", list}}.dump(2);
  std::vector<std::byte> raw(text.size());
  std::memcpy(raw.data(), text.data(), text.size());
  return raw;
}

void write_materials(PackageWriter& writer, std::span<const MaterialParameters> materials) {
  writer.add(pkg::SectionKind::materials, pkg::kNoLevel, encode_materials(materials),
             {.codec = pkg::Codec::zstd, .item_count = materials.size()});
}

std::vector<MaterialParameters> decode_materials(std::span<const std::byte> raw, std::uint64_t count,
                                                 const std::string& where) {
  bool too_deep = false;
  const auto limit_depth = [&](int depth, json::parse_event_t, json&) {
    too_deep |= depth > kMaxMetadataDepth;
    return !too_deep;
  };
  const char* text = reinterpret_cast<const char*>(raw.data());
  const json document = json::parse(text, text + raw.size(), limit_depth, false);
  if (too_deep)
    throw Error(ErrorKind::bad_input, where + ": JSON nested deeper than " + std::to_string(kMaxMetadataDepth));
  if (document.is_discarded()) throw Error(ErrorKind::bad_input, where + ": not valid JSON");
  if (!document.is_object() || !document.contains("materials") || !document["materials"].is_array())
    throw Error(ErrorKind::bad_input, where + ": no 'materials' array");
  const json& list = document["materials"];
  if (list.size() != count)
    throw Error(ErrorKind::bad_input,
                where + ": " + std::to_string(list.size()) + " materials, the TOC says " + std::to_string(count));
  std::vector<MaterialParameters> out(list.size());
  for (std::size_t i = 0; i < list.size(); ++i) {
    const json& entry = list[i];
    const std::string at = where + ": material " + std::to_string(i);
    auto need = [&](const char* key) -> const json& {
      if (!entry.is_object() || !entry.contains(key)) throw Error(ErrorKind::bad_input, at + " has no '" + key + "'");
      return entry[key];
    };
    MaterialParameters& m = out[i];
    const json& name = need("name");
    if (!name.is_string()) throw Error(ErrorKind::bad_input, at + ": 'name' is not a string");
    m.name = name.get<std::string>();
    const json &metallic = need("metallic"), &roughness = need("roughness");
    if (!read_numbers(need("base_color_factor"), m.base_color_factor) || !read_numbers(need("emissive"), m.emissive) ||
        !metallic.is_number() || !roughness.is_number())
      throw Error(ErrorKind::bad_input,
                  at + ": 'base_color_factor' must be 4 numbers, 'emissive' 3, 'metallic' and 'roughness' numbers");
    m.metallic = metallic.get<float>();
    m.roughness = roughness.get<float>();
    if (const std::string problem = range_problem(m); !problem.empty())
      throw Error(ErrorKind::bad_input, at + ": " + problem);
  }
  return out;
}

std::optional<std::vector<MaterialParameters>> read_materials(const PackageReader& reader) {
  const SectionInfo* section = reader.find(pkg::SectionKind::materials);
  if (!section) return std::nullopt;
  if (section->item_count > kMaxMaterials)
    throw Error(ErrorKind::bad_input, reader.where(*section) + ": " + std::to_string(section->item_count) +
                                          " materials, at most " + std::to_string(kMaxMaterials));
  return decode_materials(reader.read(*section), section->item_count, reader.where(*section));
}

}  // namespace vxp
