#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include <glm/geometric.hpp>

#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"

using namespace vxp;

TEST(LodPoints, OctahedralNormalsStayWithinTheStatedBound) {
  std::mt19937 rng(1);
  std::normal_distribution<float> g;
  double worst = 0;
  std::vector<glm::vec3> normals = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},          {0, -1, 0},
                                    {0, 0, 1}, {0, 0, -1}, {-0.0f, -0.0f, -1}, {1, 1, -1e-7f}};
  for (int i = 0; i < 200000; ++i) normals.push_back({g(rng), g(rng), g(rng)});
  for (auto n : normals) {
    n = glm::normalize(n);
    const glm::vec3 d = decode_octahedral(encode_octahedral(n));
    // atan2(|a x b|, a . b) in double: acos of a dot product near 1 would drown the error in rounding.
    const glm::dvec3 a = glm::normalize(glm::dvec3(n)), b = glm::normalize(glm::dvec3(d));
    const double angle = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) * 180 / M_PI;
    worst = std::max(worst, angle);
    ASSERT_NEAR(glm::length(d), 1.0f, 1e-5f);
  }
  EXPECT_LE(worst, kOctahedralMaxErrorDegrees);
}

TEST(LodPoints, RecordRoundTripKeepsCellMaterialColourAndUv) {
  Point p;
  p.cell = {4095, 17, 2048};
  p.material = 65535;
  p.normal = glm::normalize(glm::vec3(0.3f, -0.4f, -0.866f));
  p.uv = {0.25f, 1.0f};
  p.srgba = {1, 128, 255, 7};
  const Point q = decode_point(encode_point(p));
  EXPECT_EQ(q.cell, p.cell);
  EXPECT_EQ(q.material, p.material);
  EXPECT_EQ(q.srgba, p.srgba);
  EXPECT_NEAR(q.uv.x, 0.25f, 1.0f / 65535);
  EXPECT_FLOAT_EQ(q.uv.y, 1.0f);
  EXPECT_GT(glm::dot(q.normal, p.normal), std::cos(kOctahedralMaxErrorDegrees * M_PI / 180));
}

TEST(LodPoints, RecordLayoutIsTheSpecsFiveWords) {
  Point p;
  p.cell = {0x0102, 0x0304, 0x0506};
  p.material = 0x0708;
  p.srgba = {0x11, 0x22, 0x33, 0x44};
  const PointRecord r = encode_point(p);
  std::uint32_t words[5];
  std::memcpy(words, &r, sizeof words);
  EXPECT_EQ(words[0], 0x03040102u);
  EXPECT_EQ(words[1], 0x07080506u);
  EXPECT_EQ(words[4], 0x44332211u);
}

TEST(LodPoints, MortonCodeInterleavesXFirst) {
  EXPECT_EQ(morton_code(1, 0, 0), 1u);
  EXPECT_EQ(morton_code(0, 1, 0), 2u);
  EXPECT_EQ(morton_code(0, 0, 1), 4u);
  EXPECT_EQ(morton_code(3, 3, 3), 63u);
  EXPECT_EQ(morton_code((1u << 21) - 1, 0, 0), 0x1249249249249249ull);
}

TEST(LodPoints, MortonDecodeInvertsMortonCode) {
  for (std::uint32_t x : {0u, 1u, 5u, 65535u, (1u << 21) - 1})
    for (std::uint32_t y : {0u, 3u, 4096u})
      for (std::uint32_t z : {0u, 7u, 65535u}) EXPECT_EQ(morton_decode(morton_code(x, y, z)), glm::u32vec3(x, y, z));
}
