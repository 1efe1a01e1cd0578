#include "vxp/formats/lod_points.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include "vxp/formats/error.h"

namespace vxp {

namespace {

std::uint16_t to_snorm16(float v) {
  return static_cast<std::uint16_t>(static_cast<std::int16_t>(std::lround(std::clamp(v, -1.0f, 1.0f) * 32767.0f)));
}
float from_snorm16(std::uint16_t v) { return std::max(static_cast<std::int16_t>(v) / 32767.0f, -1.0f); }
std::uint16_t to_unorm16(float v) {
  return static_cast<std::uint16_t>(std::lround(std::clamp(v, 0.0f, 1.0f) * 65535.0f));
}
float from_unorm16(std::uint16_t v) { return v / 65535.0f; }
float sign_not_zero(float v) { return v >= 0.0f ? 1.0f : -1.0f; }

std::uint64_t spread_bits(std::uint32_t v) {
  std::uint64_t x = v & 0x1fffff;  // 21 bits per axis
  x = (x | x << 32) & 0x1f00000000ffffULL;
  x = (x | x << 16) & 0x1f0000ff0000ffULL;
  x = (x | x << 8) & 0x100f00f00f00f00fULL;
  x = (x | x << 4) & 0x10c30c30c30c30c3ULL;
  x = (x | x << 2) & 0x1249249249249249ULL;
  return x;
}

std::uint32_t compact_bits(std::uint64_t x) {
  x &= 0x1249249249249249ULL;
  x = (x ^ (x >> 2)) & 0x10c30c30c30c30c3ULL;
  x = (x ^ (x >> 4)) & 0x100f00f00f00f00fULL;
  x = (x ^ (x >> 8)) & 0x1f0000ff0000ffULL;
  x = (x ^ (x >> 16)) & 0x1f00000000ffffULL;
  x = (x ^ (x >> 32)) & 0x1fffffULL;
  return static_cast<std::uint32_t>(x);
}

}  // namespace

std::uint32_t encode_octahedral(glm::vec3 n) {
  n /= std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  glm::vec2 p(n.x, n.y);
  if (n.z < 0.0f)
    p = glm::vec2((1.0f - std::abs(n.y)) * sign_not_zero(n.x), (1.0f - std::abs(n.x)) * sign_not_zero(n.y));
  return std::uint32_t(to_snorm16(p.x)) | std::uint32_t(to_snorm16(p.y)) << 16;
}

glm::vec3 decode_octahedral(std::uint32_t packed) {
  glm::vec2 p(from_snorm16(packed & 0xffff), from_snorm16(packed >> 16));
  glm::vec3 n(p.x, p.y, 1.0f - std::abs(p.x) - std::abs(p.y));
  float t = std::max(-n.z, 0.0f);
  n.x += n.x >= 0.0f ? -t : t;
  n.y += n.y >= 0.0f ? -t : t;
  return glm::normalize(n);
}

PointRecord encode_point(const Point& p) {
  PointRecord r{};
  r.x = p.cell.x;
  r.y = p.cell.y;
  r.z = p.cell.z;
  r.material = p.material;
  r.normal = encode_octahedral(p.normal);
  r.uv = std::uint32_t(to_unorm16(p.uv.x)) | std::uint32_t(to_unorm16(p.uv.y)) << 16;
  r.srgba = std::uint32_t(p.srgba.r) | std::uint32_t(p.srgba.g) << 8 | std::uint32_t(p.srgba.b) << 16 |
            std::uint32_t(p.srgba.a) << 24;
  return r;
}

Point decode_point(const PointRecord& r) {
  Point p;
  p.cell = {r.x, r.y, r.z};
  p.material = r.material;
  p.normal = decode_octahedral(r.normal);
  p.uv = {from_unorm16(r.uv & 0xffff), from_unorm16(r.uv >> 16)};
  p.srgba = {r.srgba & 0xff, (r.srgba >> 8) & 0xff, (r.srgba >> 16) & 0xff, r.srgba >> 24};
  return p;
}

std::uint64_t morton_code(std::uint32_t x, std::uint32_t y, std::uint32_t z) {
  return spread_bits(x) | spread_bits(y) << 1 | spread_bits(z) << 2;
}

glm::u32vec3 morton_decode(std::uint64_t code) {
  return {compact_bits(code), compact_bits(code >> 1), compact_bits(code >> 2)};
}

}  // namespace vxp
