// The metadata section: a JSON document describing the source mesh, the voxel grid and the stages that
// wrote the package. The grid transform is recorded exactly (doubles written with round-trip precision).
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include <nlohmann/json.hpp>

namespace vxp {

class PackageReader;
class PackageWriter;

// Voxel (i, j, k) of the finest level covers the half-open cell [i, i+1) x [j, j+1) x [k, k+1) in voxel
// coordinates; object (source mesh) coordinates p map to voxel coordinates v = (p - origin) / voxel_size.
// Normalized object space, where the proxy lives, is n = 2 v / 2^finest_level - 1, i.e. [-1, 1]^3.
struct GridTransform {
  std::uint32_t finest_level = 0;
  std::array<double, 3> origin{};  // object coordinates of the grid's minimum corner
  double voxel_size = 0;           // edge of a finest-level voxel in object units

  std::array<double, 3> object_to_voxel(const std::array<double, 3>& p) const;
  std::array<double, 3> voxel_to_object(const std::array<double, 3>& v) const;
  std::array<double, 3> normalized_to_object(const std::array<double, 3>& n) const;
  // Row-major 4x4 matrix of object_to_voxel, for tools that want a matrix.
  std::array<double, 16> object_to_voxel_matrix() const;
};

struct Metadata {
  std::string source_file;
  std::array<double, 3> bounds_min{};  // of the source mesh, object coordinates
  std::array<double, 3> bounds_max{};
  GridTransform grid;
  // Per stage that wrote the package: {"version": "...", "parameters": {...}, ...}.
  nlohmann::json stages = nlohmann::json::object();
};

nlohmann::json to_json(const Metadata& metadata);
// Throws vxp::Error (bad_input) naming `where` and the field that is missing or of the wrong type.
Metadata metadata_from_json(const nlohmann::json& json, const std::string& where);

// Metadata nested deeper than this is refused (stages write flat parameter objects).
inline constexpr int kMaxMetadataDepth = 32;

// Reads the metadata section (which every package has). Throws vxp::Error (bad_input) if it is absent,
// corrupted, not JSON, or lacks a field.
Metadata read_metadata(const PackageReader& reader);
void write_metadata(PackageWriter& writer, const Metadata& metadata);

}  // namespace vxp
