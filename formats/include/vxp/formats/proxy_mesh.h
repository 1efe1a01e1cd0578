// The proxy sections: simplified triangle meshes that enclose every voxel (paper 4.2.1), in normalized object
// space [-1, 1]^3 (metadata.h says how that maps to source coordinates). proxy_mesh is the whole object's (all a
// 2.0 package has); level_proxy_mesh[L] (2.1, optional, same payload) encloses every cell of level L. SPEC.md,
// "proxy_mesh", says which serves a level.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vxp {

class PackageReader;
struct SectionInfo;

struct ProxyMesh {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside
};

// Raw section bytes: u32 vertex_count, u32 triangle_count, u64 reserved, then vertex_count x 3 float32,
// then triangle_count x 3 u32 (SPEC.md, "proxy_mesh").
std::vector<std::byte> encode_proxy_mesh(const ProxyMesh& mesh);
// Throws vxp::Error (bad_input) naming `where` for a size mismatch, a non-finite vertex or an index out of range.
ProxyMesh decode_proxy_mesh(std::span<const std::byte> raw, const std::string& where);

// The proxy that serves level `level`: the package's level_proxy_mesh[level], else that of the nearest coarser
// level that has one (it encloses this level's cells too, each lying in one of its cells), else the whole-object
// proxy_mesh; nullptr if the package has none of these.
const SectionInfo* proxy_section_for_level(const PackageReader& reader, std::uint32_t level);
// Reads and decodes that section (checksum verified, triangle count checked against the TOC). Throws vxp::Error
// (bad_input) naming the file when there is none, or the section does not decode.
ProxyMesh read_proxy_for_level(const PackageReader& reader, std::uint32_t level);

}  // namespace vxp
