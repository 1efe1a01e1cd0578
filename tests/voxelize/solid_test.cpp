// --solid: the interior of closed meshes is flooded from outside; open meshes get none.
#include <gtest/gtest.h>

#include "analytic_meshes.h"
#include "vxp/formats/error.h"

namespace vxp::test {
namespace {

TEST(Solid, AGridAlignedCubeBecomesTheFullBlockOfCellsTouchingIt) {
  VoxelizeOptions options;
  options.grid = GridTransform{5, {-0.5, -0.5, -0.5}, 1.0 / 16};
  options.solid = true;
  VoxelizeStats stats;
  const VoxelGridSet grids = voxelize(box({0, 0, 0}, {1, 1, 1}), options, "cube", &stats);
  // Surface: cells 7..24 less 9..22 (3088); interior: the 14^3 = 2744 cells 9..22; together 18^3.
  EXPECT_EQ(stats.interior_voxels, 2744u);
  VoxelSet expected;
  for (int z = 7; z <= 24; ++z)
    for (int y = 7; y <= 24; ++y)
      for (int x = 7; x <= 24; ++x) expected.emplace(x, y, z);
  EXPECT_EQ(voxel_set(grids), expected);
}

TEST(Solid, AnOpenMeshHasNoInterior) {
  VoxelizeOptions options;
  options.level = 6;
  options.solid = true;
  VoxelizeStats stats;
  TriangleSoup cup = box({-1, -1, -1}, {1, 1, 1});
  cup.corners.resize(cup.corners.size() - 6);  // drop the +x face: a box open on one side
  cup.material.resize(cup.material.size() - 2);
  voxelize(cup, options, "open box", &stats);
  EXPECT_EQ(stats.interior_voxels, 0u);
}

TEST(Solid, ASolidSphereHasTheVoxelCountOfTheAnalyticBallWithinTwoPercent) {
  const glm::dvec3 centre(0.1, -0.2, 0.3);
  VoxelizeOptions options;
  options.level = 7;
  options.solid = true;
  const VoxelGridSet grids = voxelize(icosphere(centre, 1.0, 5), options, "ball");
  const int n = 1 << 7;
  const double s = grids.grid.voxel_size;
  std::size_t expected = 0;  // cells whose closed box meets the ball
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        const int ijk[3] = {x, y, z};
        double near2 = 0;
        for (int a = 0; a < 3; ++a) {
          const double lo = grids.grid.origin[a] + ijk[a] * s;
          const double d = std::clamp(centre[a], lo, lo + s) - centre[a];
          near2 += d * d;
        }
        expected += near2 <= 1.0;
      }
  EXPECT_NEAR(static_cast<double>(grids.surface->activeVoxelCount()) / static_cast<double>(expected), 1.0, 0.02);
}

TEST(Solid, IsRefusedAboveTheDenseLimit) {
  VoxelizeOptions options;
  options.level = kMaxSolidLevel + 1;
  options.solid = true;
  EXPECT_THROW(voxelize(box({0, 0, 0}, {1, 1, 1}), options, "cube"), Error);
}

}  // namespace
}  // namespace vxp::test
