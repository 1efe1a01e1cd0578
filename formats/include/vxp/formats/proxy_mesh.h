// The proxy_mesh section: the simplified triangle mesh that encloses every voxel (paper 4.2.1), in
// normalized object space [-1, 1]^3 (metadata.h says how that maps to source coordinates).
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vxp {

struct ProxyMesh {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise seen from outside
};

// Raw section bytes: u32 vertex_count, u32 triangle_count, u64 reserved, then vertex_count x 3 float32,
// then triangle_count x 3 u32 (SPEC.md, "proxy_mesh").
std::vector<std::byte> encode_proxy_mesh(const ProxyMesh& mesh);
// Throws vxp::Error (bad_input) naming `where` for a size mismatch, a non-finite vertex or an index out of range.
ProxyMesh decode_proxy_mesh(std::span<const std::byte> raw, const std::string& where);

}  // namespace vxp
