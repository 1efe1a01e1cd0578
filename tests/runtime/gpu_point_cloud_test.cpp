// The GPU's decoding of the package's point records (GLSL unpack*) against the C++ decoder.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>

#include "test_support.h"
#include "vxp/formats/error.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/gpu_point_cloud.h"

using namespace vxp;

TEST(GpuPointCloud, DecodesEveryRecordAsTheCppDecoderDoes) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  test::write_sphere_package(path);
  GlContext context;
  const PackageReader reader(path);
  const GpuPointCloud cloud(reader, 5);
  const auto points = test::sphere_points(5);
  ASSERT_EQ(cloud.size(), points.size());
  const auto decoded = cloud.download_decoded();
  for (std::size_t i = 0; i < points.size(); ++i) {
    const Point cpu = decode_point(encode_point(points[i]));
    const glm::vec3 centre = (glm::vec3(cpu.cell) + 0.5f) / 32.0f * 2.0f - 1.0f;
    ASSERT_NEAR(glm::distance(glm::vec3(decoded[i].position), centre), 0.0f, 1e-6f) << "point " << i;
    ASSERT_EQ(decoded[i].position.w, float(cpu.material));
    ASSERT_GT(glm::dot(glm::vec3(decoded[i].normal), cpu.normal), 0.99999f) << "point " << i;
    ASSERT_NEAR(decoded[i].uv.x, cpu.uv.x, 1e-6f);
    ASSERT_NEAR(decoded[i].uv.y, cpu.uv.y, 1e-6f);
    ASSERT_NEAR(decoded[i].srgba.r * 255.0f, float(cpu.srgba.r), 1e-3f);
    ASSERT_NEAR(decoded[i].srgba.b * 255.0f, float(cpu.srgba.b), 1e-3f);
  }
  EXPECT_EQ(cloud.gpu_bytes(), points.size() * 20);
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
