// Coverage: every point of the surface lies in a set voxel (a conservative voxelization has no holes).
#include <gtest/gtest.h>

#include <string>

#include "analytic_meshes.h"

namespace vxp::test {
namespace {

struct CoverageCase {
  std::string mesh;
  std::uint32_t level;
};

TriangleSoup mesh_named(const std::string& name) {
  if (name == "sphere") return icosphere({0.1, -0.2, 0.3}, 1.0, 5);
  if (name == "box") return box({-0.4, -0.3, -0.2}, {0.5, 0.35, 0.25}, rotation_xyz(0.3, 0.5, 0.7));
  if (name == "torus") return torus(1.0, 0.3, 96, 48);
  // A plate much thinner than a voxel, tilted against every grid axis.
  return box({-1, -0.7, -0.0005}, {1, 0.7, 0.0005}, rotation_xyz(0.4, -0.25, 0.15));
}

class Coverage : public ::testing::TestWithParam<CoverageCase> {};

TEST_P(Coverage, AMillionRandomSurfacePointsAllLieInSetVoxels) {
  const TriangleSoup soup = mesh_named(GetParam().mesh);
  VoxelizeOptions options;
  options.level = GetParam().level;
  const VoxelGridSet grids = voxelize(soup, options, GetParam().mesh);
  auto surface = grids.surface->getConstAccessor();
  const auto points = sample_surface(soup, 1000000, 1234 + GetParam().level);
  std::size_t missed = 0;
  for (const auto& p : points) {
    const auto v = voxel_of(grids.grid, p);
    if (!surface.isValueOn(openvdb::Coord(v[0], v[1], v[2]))) ++missed;
  }
  EXPECT_EQ(missed, 0u) << "of " << points.size() << " points";
}

std::vector<CoverageCase> all_cases() {
  std::vector<CoverageCase> cases;
  for (const char* mesh : {"sphere", "box", "torus", "thin_tilted_plate"})
    for (std::uint32_t level = 6; level <= 9; ++level) cases.push_back({mesh, level});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(AnalyticMeshes, Coverage, ::testing::ValuesIn(all_cases()), [](const auto& info) {
  return info.param.mesh + "_level" + std::to_string(info.param.level);
});

}  // namespace
}  // namespace vxp::test
