// The package's material table (format 2.2, SPEC.md "materials"): per material the parameters of glTF 2.0's
// metallic-roughness model that the voxels do not bake in. The base colour (factor x texture x vertex colour)
// is baked into each point's colour; what shading needs beside it is here: metallic, roughness and the emissive
// colour, looked up by the point's material index (PointRecord::material). The base colour factor is kept too,
// for tools and for a reader that wants the material as the file gave it.
//
// Stored as JSON (UTF-8), one object per material in the source's material order; a package without this
// section (one converted from a format without such materials, or by vxp before 2.2) is shaded with the
// renderer's plain model. The decoder is safe on untrusted input: it refuses anything but the schema below,
// naming the section, the material and the key.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace vxp {

class PackageReader;
class PackageWriter;

// glTF 2.0 material parameters (3.9.2), with glTF's defaults.
struct MaterialParameters {
  std::string name;
  std::array<float, 4> base_color_factor{1, 1, 1, 1};  // linear RGBA, each in [0, 1]
  float metallic = 1.0f;                               // [0, 1]
  float roughness = 1.0f;                              // [0, 1] (perceptual: alpha = roughness^2)
  std::array<float, 3> emissive{0, 0, 0};              // linear RGB, each finite and >= 0
  bool operator==(const MaterialParameters&) const = default;
};

// At most this many materials: a point's material index is 16 bits.
inline constexpr std::size_t kMaxMaterials = 65536;

// The raw bytes of the materials section (JSON, SPEC.md). Throws vxp::Error (usage) for more than kMaxMaterials
// or a parameter outside its range.
std::vector<std::byte> encode_materials(std::span<const MaterialParameters> materials);
// Appends the materials section (zstd unless `codec` says none); item_count is the number of materials.
void write_materials(PackageWriter& writer, std::span<const MaterialParameters> materials);

// Decodes the section's raw bytes, which must hold `count` materials. Throws vxp::Error (bad_input) naming
// `where`, the material and the key for text that is not JSON, nesting deeper than 32, a missing key, a value
// of another type or outside its range, or a count that differs.
std::vector<MaterialParameters> decode_materials(std::span<const std::byte> raw, std::uint64_t count,
                                                 const std::string& where);
// The package's materials, or nullopt when it has no materials section. Throws vxp::Error (bad_input) when the
// section is there but damaged.
std::optional<std::vector<MaterialParameters>> read_materials(const PackageReader& reader);

}  // namespace vxp
