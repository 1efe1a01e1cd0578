// The point records of the voxel point cloud (paper 4.1): 20 bytes a point, read by the GPU as five
// 32-bit words (GLSL unpackSnorm2x16 / unpackUnorm2x16 / unpackUnorm4x8). The lod_points section stores
// them compactly at rest (lod_points_codec.h); decoding yields these records.
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <glm/vec2.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

namespace vxp {

// As the GPU reads them (SPEC.md, "Point records"). Points of a level are in Morton order of their cell.
struct PointRecord {
  std::uint16_t x, y, z;   // cell at this level, 0 .. 2^level - 1
  std::uint16_t material;  // index into the materials section
  std::uint32_t normal;    // octahedral unit normal, two snorm16 (x low, y high)
  std::uint32_t uv;        // two unorm16 (u low, v high); u, v in [0, 1] after wrapping
  std::uint32_t srgba;     // base colour RGBA8, sRGB-encoded, R in the low byte
};
static_assert(sizeof(PointRecord) == 20);

// A point as stages and tests see it.
struct Point {
  glm::u16vec3 cell{0};
  glm::vec3 normal{0, 0, 1};  // unit length
  glm::vec2 uv{0};
  glm::u8vec4 srgba{255};
  std::uint16_t material = 0;
};

// Octahedral encoding (Cigolle et al. 2014) with 16-bit components: the decoded normal is within
// kOctahedralMaxErrorDegrees of the input.
std::uint32_t encode_octahedral(glm::vec3 unit_normal);
glm::vec3 decode_octahedral(std::uint32_t packed);
inline constexpr double kOctahedralMaxErrorDegrees = 0.01;

PointRecord encode_point(const Point& point);
Point decode_point(const PointRecord& record);

// Morton (Z-order) code of a cell, x in the lowest bit: the order of points in a level.
std::uint64_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z);
// The cell of a Morton code (21 bits per axis).
glm::u32vec3 morton_decode(std::uint64_t code);

}  // namespace vxp
