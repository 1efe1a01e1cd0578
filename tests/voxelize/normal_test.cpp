// Normals: on a sphere, voxel normals follow the analytic normal; on a thin sheet, they show one side.
#include <gtest/gtest.h>

#include <cmath>

#include "analytic_meshes.h"

namespace vxp::test {
namespace {

TEST(Normals, NinetyNinePercentOfSphereVoxelNormalsAreWithinFiveDegreesAtLevel8) {
  const glm::dvec3 centre(0.1, -0.2, 0.3);
  VoxelizeOptions options;
  options.level = 8;
  const VoxelGridSet grids = voxelize(icosphere(centre, 1.0, 5), options, "sphere");
  auto normal = grids.normal->getConstAccessor();
  std::size_t good = 0, total = 0;
  const double s = grids.grid.voxel_size;
  for (auto it = grids.surface->cbeginValueOn(); it; ++it, ++total) {
    const auto c = it.getCoord();
    const glm::dvec3 p(grids.grid.origin[0] + (c.x() + 0.5) * s, grids.grid.origin[1] + (c.y() + 0.5) * s,
                       grids.grid.origin[2] + (c.z() + 0.5) * s);
    const glm::dvec3 expected = glm::normalize(p - centre);
    const auto n = normal.getValue(c);
    const double cosine = (expected.x * n.x() + expected.y * n.y() + expected.z * n.z()) / n.length();
    if (cosine >= std::cos(5.0 * M_PI / 180.0)) ++good;
  }
  ASSERT_GT(total, 100000u);
  EXPECT_GE(static_cast<double>(good) / total, 0.99) << good << " of " << total;
}

TEST(Normals, AreUnitLength) {
  VoxelizeOptions options;
  options.level = 6;
  const VoxelGridSet grids = voxelize(torus(1, 0.3, 48, 24), options, "torus");
  auto normal = grids.normal->getConstAccessor();
  for (auto it = grids.surface->cbeginValueOn(); it; ++it)
    ASSERT_NEAR(normal.getValue(it.getCoord()).length(), 1.0, 1e-5);
}

TEST(Normals, ThinSheetVoxelsShowOneSideNotTheCancelledAverage) {
  // Both faces of a plate 1/1000 of a voxel thick fall in the same voxels; their normals cancel.
  VoxelizeOptions options;
  options.level = 6;
  VoxelizeStats stats;
  const VoxelGridSet grids =
      voxelize(box({-1, -1, -0.0001}, {1, 1, 0.0001}, rotation_xyz(0.2, 0.1, 0)), options, "plate", &stats);
  EXPECT_GT(stats.thin_sheet_voxels, 0u);
  const glm::dvec3 plate_normal = rotation_xyz(0.2, 0.1, 0) * glm::dvec3(0, 0, 1);
  auto normal = grids.normal->getConstAccessor();
  std::size_t along = 0, total = 0;
  for (auto it = grids.surface->cbeginValueOn(); it; ++it, ++total) {
    const auto n = normal.getValue(it.getCoord());
    if (std::abs(n.x() * plate_normal.x + n.y() * plate_normal.y + n.z() * plate_normal.z) > 0.99) ++along;
  }
  EXPECT_GE(static_cast<double>(along) / total, 0.95) << along << " of " << total;
}

}  // namespace
}  // namespace vxp::test
