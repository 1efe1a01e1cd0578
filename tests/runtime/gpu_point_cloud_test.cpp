// The compact points on the GPU (runtime/include/vxp/runtime/gpu_point_cloud.h) against the C++ decoder.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include <glm/geometric.hpp>

#include "test_support.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/gpu_point_cloud.h"

using namespace vxp;

// The GPU's decoding of the compact points (point_fetch.glsl) against the C++ decoder of the package's records:
// the same cells and materials, normals within the 12-bit octahedral precision, colours within RGB565's.
TEST(GpuPointCloud, DecodesEveryPointAsTheCppDecoderDoes) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  test::write_sphere_package(path);
  GlContext context;
  const PackageReader reader(path);
  const GpuPointCloud cloud(reader, 5, true);
  const auto points = test::sphere_points(5);
  ASSERT_EQ(cloud.size(), points.size());
  const auto decoded = cloud.download_decoded();
  double worst_degrees = 0;
  int worst_colour = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point cpu = decode_point(encode_point(points[i]));
    const glm::vec3 centre = (glm::vec3(cpu.cell) + 0.5f) / 32.0f * 2.0f - 1.0f;
    ASSERT_NEAR(glm::distance(glm::vec3(decoded[i].position), centre), 0.0f, 1e-6f) << "point " << i;
    ASSERT_EQ(decoded[i].position.w, float(cpu.material));
    const double cosine = std::min(1.0f, glm::dot(glm::vec3(decoded[i].normal), cpu.normal));
    worst_degrees = std::max(worst_degrees, std::acos(cosine) * 180 / M_PI);
    EXPECT_EQ(decoded[i].normal.w, 0.0f) << "no surface offsets in this package";
    for (int c = 0; c < 3; ++c)
      worst_colour = std::max(worst_colour, int(std::lround(std::abs(decoded[i].srgba[c] * 255.0f - cpu.srgba[c]))));
  }
  EXPECT_LT(worst_degrees, normal_max_error_degrees(12) + 0.02) << "12 bits a component, as the package at rest";
  EXPECT_LE(worst_colour, 5) << "RGB565: at most half a step of 255/31";
  // 4 bytes of surface, 2 of colour and 1 of material (the sphere's points differ in both), 8 of cells a point.
  const auto differ = [&](auto field) {
    return std::any_of(points.begin(), points.end(), [&](const Point& p) { return field(p) != field(points[0]); });
  };
  ASSERT_TRUE(differ([](const Point& p) { return p.srgba; }));
  ASSERT_TRUE(differ([](const Point& p) { return p.material; }));
  EXPECT_EQ(cloud.gpu_bytes(), points.size() * (4 + 2 + 1 + 8));
  EXPECT_EQ(GpuPointCloud(reader, 5).gpu_bytes(), points.size() * (4 + 2 + 1)) << "without the points mode's cells";
}

// The packing on the CPU: the normal at 12 bits and the offset byte in the surface word, RGB565 rounding.
TEST(GpuPointCloud, SurfaceWordsAndColoursPackAsTheShadersUnpackThem) {
  PointRecord r{};
  r.normal = encode_octahedral(glm::normalize(glm::vec3(0.3f, -0.5f, 0.8f)));
  const std::uint32_t word = gpu_surface_word(r, -5);
  EXPECT_EQ(static_cast<std::int8_t>(word >> 24), -5);
  const auto snorm12 = [](std::uint32_t bits) { return double(std::int32_t(bits << 20) >> 20) / 2047.0; };
  EXPECT_NEAR(snorm12(word & 0xFFFu), double(std::int16_t(r.normal & 0xFFFF)) / 32767.0, 0.5 / 2047);
  EXPECT_NEAR(snorm12((word >> 12) & 0xFFFu), double(std::int16_t(r.normal >> 16)) / 32767.0, 0.5 / 2047);
  EXPECT_EQ(gpu_colour(0xFFFFFFFFu), 0xFFFFu);
  EXPECT_EQ(gpu_colour(0xFF000000u), 0u);
  EXPECT_EQ(gpu_colour(0x000000FFu), 31u) << "red in the low bits";
  EXPECT_EQ(gpu_colour(0x0000FF00u), 63u << 5);
  EXPECT_EQ(gpu_colour(0x00FF0000u), 31u << 11);
  EXPECT_EQ(gpu_colour(0x00000084u), 16u) << "132/255 * 31 = 16.05";
}

TEST(GpuPointCloud, AMissingLevelIsBadInput) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  test::write_sphere_package(path);
  GlContext context;
  try {
    GpuPointCloud cloud(PackageReader(path), 9);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("lod_points[9]"), std::string::npos) << e.what();
  }
}
