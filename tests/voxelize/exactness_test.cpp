// Tightness and exact counts: set voxels are near the surface, and boxes on the grid give the documented counts.
#include <gtest/gtest.h>

#include <cmath>

#include <openvdb/math/Proximity.h>

#include "analytic_meshes.h"

namespace vxp::test {
namespace {

// Every set voxel's cell meets the mesh, so its centre is within half a cell diagonal of some triangle
// (OpenVDB's closest point on triangle, brute force over all triangles).
void expect_every_voxel_near_the_mesh(const TriangleSoup& soup, std::uint32_t level) {
  VoxelizeOptions options;
  options.level = level;
  const VoxelGridSet grids = voxelize(soup, options, "mesh");
  const double s = grids.grid.voxel_size;
  const double limit = 0.5 * std::sqrt(3.0) * s * (1 + 1e-9);
  std::size_t far = 0, count = 0;
  for (auto it = grids.surface->cbeginValueOn(); it; ++it, ++count) {
    const openvdb::Coord c = it.getCoord();
    const openvdb::Vec3d centre(grids.grid.origin[0] + (c.x() + 0.5) * s, grids.grid.origin[1] + (c.y() + 0.5) * s,
                                grids.grid.origin[2] + (c.z() + 0.5) * s);
    double best = INFINITY;
    for (std::size_t t = 0; t < soup.triangle_count() && best > limit; ++t) {
      const auto& a = soup.corners[3 * t];
      const auto& b = soup.corners[3 * t + 1];
      const auto& d = soup.corners[3 * t + 2];
      openvdb::Vec3d uvw;
      const openvdb::Vec3d q = openvdb::math::closestPointOnTriangleToPoint(
          openvdb::Vec3d(a[0], a[1], a[2]), openvdb::Vec3d(b[0], b[1], b[2]), openvdb::Vec3d(d[0], d[1], d[2]), centre,
          uvw);
      best = std::min(best, (q - centre).length());
    }
    if (best > limit) ++far;
  }
  EXPECT_GT(count, 0u);
  EXPECT_EQ(far, 0u) << "of " << count << " voxels lie farther than half a cell diagonal from the mesh";
}

TEST(Tightness, EverySphereVoxelIsWithinHalfACellDiagonalOfTheMesh) {
  expect_every_voxel_near_the_mesh(icosphere({0, 0, 0}, 1.0, 2), 6);
}

TEST(Tightness, EveryTorusVoxelIsWithinHalfACellDiagonalOfTheMesh) {
  expect_every_voxel_near_the_mesh(torus(1.0, 0.3, 24, 12), 6);
}

TEST(Tightness, EveryThinPlateVoxelIsWithinHalfACellDiagonalOfTheMesh) {
  expect_every_voxel_near_the_mesh(box({-1, -0.7, -0.0005}, {1, 0.7, 0.0005}, rotation_xyz(0.4, -0.25, 0.15)), 6);
}

// The number of cells an exact sphere surface crosses: nearest cell point inside, farthest outside (closed cells).
std::size_t analytic_sphere_cells(const GridTransform& grid, const glm::dvec3& centre, double radius) {
  const int n = 1 << grid.finest_level;
  const double s = grid.voxel_size;
  std::size_t count = 0;
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) {
        double near2 = 0, far2 = 0;
        const int ijk[3] = {x, y, z};
        for (int a = 0; a < 3; ++a) {
          const double lo = grid.origin[a] + ijk[a] * s, hi = lo + s;
          const double nearest = std::clamp(centre[a], lo, hi);
          const double farthest = std::abs(centre[a] - lo) > std::abs(centre[a] - hi) ? lo : hi;
          near2 += (nearest - centre[a]) * (nearest - centre[a]);
          far2 += (farthest - centre[a]) * (farthest - centre[a]);
        }
        if (near2 <= radius * radius && radius * radius <= far2) ++count;
      }
  return count;
}

TEST(Tightness, SphereVoxelCountIsWithinTwoPercentOfTheAnalyticSphere) {
  const glm::dvec3 centre(0.1, -0.2, 0.3);
  const TriangleSoup soup = icosphere(centre, 1.0, 6);  // 81,920 triangles, chord error ~3e-4 of the radius
  for (std::uint32_t level : {7u, 8u}) {
    VoxelizeOptions options;
    options.level = level;
    const VoxelGridSet grids = voxelize(soup, options, "sphere");
    const double expected = static_cast<double>(analytic_sphere_cells(grids.grid, centre, 1.0));
    const double actual = static_cast<double>(grids.surface->activeVoxelCount());
    EXPECT_NEAR(actual / expected, 1.0, 0.02)
        << "level " << level << ": " << actual << " voxels, analytic " << expected;
  }
}

// A cube of n = 16 cells whose faces lie exactly on cell boundaries (grid: level 5, voxel size 1/16, origin -1/2,
// all dyadic, so the test is decided exactly). Each face plane x = a touches the closed cells a-1 and a, so the
// set is the (n+2)^3 block minus the (n-2)^3 cells that do not reach the boundary: 18^3 - 14^3 = 3088.
GridTransform dyadic_grid() {
  GridTransform grid;
  grid.finest_level = 5;
  grid.voxel_size = 1.0 / 16;
  grid.origin = {-0.5, -0.5, -0.5};
  return grid;
}

VoxelSet cube_shell(int first, int last_inclusive, int interior_first, int interior_last) {
  VoxelSet set;
  for (int z = first; z <= last_inclusive; ++z)
    for (int y = first; y <= last_inclusive; ++y)
      for (int x = first; x <= last_inclusive; ++x) {
        const bool interior = x >= interior_first && x <= interior_last && y >= interior_first && y <= interior_last &&
                              z >= interior_first && z <= interior_last;
        if (!interior) set.emplace(x, y, z);
      }
  return set;
}

TEST(GridAlignedCube, FacesOnCellBoundariesSetBothNeighbouringLayers3088Voxels) {
  VoxelizeOptions options;
  options.grid = dyadic_grid();
  const VoxelGridSet grids = voxelize(box({0, 0, 0}, {1, 1, 1}), options, "cube");
  // Cube spans voxel coordinates [8, 24]: cells 7..24 touch it, cells 9..22 do not reach its faces.
  const VoxelSet expected = cube_shell(7, 24, 9, 22);
  EXPECT_EQ(expected.size(), 3088u);
  EXPECT_EQ(voxel_set(grids), expected);
}

TEST(GridAlignedCube, ShiftedByHalfACellSetsOneLayerPerFace1538Voxels) {
  VoxelizeOptions options;
  options.grid = dyadic_grid();
  const double h = 1.0 / 32;
  const VoxelGridSet grids = voxelize(box({h, h, h}, {1 + h, 1 + h, 1 + h}), options, "cube");
  // Cube spans [8.5, 24.5]: faces cut through cells 8 and 24 only: (n+1)^3 - (n-1)^3 = 17^3 - 15^3.
  const VoxelSet expected = cube_shell(8, 24, 9, 23);
  EXPECT_EQ(expected.size(), 1538u);
  EXPECT_EQ(voxel_set(grids), expected);
}

TEST(GridAlignedCube, AutomaticGridPadsTheCubeAndCoversItsSurface) {
  VoxelizeOptions options;
  options.level = 6;
  const TriangleSoup soup = box({0, 0, 0}, {1, 1, 1});
  const VoxelGridSet grids = voxelize(soup, options, "cube");
  auto surface = grids.surface->getConstAccessor();
  for (const auto& p : sample_surface(soup, 200000, 7)) {
    const auto v = voxel_of(grids.grid, p);
    ASSERT_TRUE(surface.isValueOn(openvdb::Coord(v[0], v[1], v[2]))) << p.x << " " << p.y << " " << p.z;
  }
  // One empty voxel (at least) between the cube and the grid border on every side.
  const openvdb::CoordBBox bbox = grids.surface->evalActiveVoxelBoundingBox();
  EXPECT_GE(bbox.min().x(), 0);
  EXPECT_LE(bbox.max().x(), 63);
  EXPECT_EQ(grids.grid.voxel_size, 1.0 / 61.5);
}

TEST(DegenerateInput, ZeroAreaTrianglesAreSkippedAndCounted) {
  TriangleSoup soup = icosphere({0, 0, 0}, 1, 1);
  soup.corners.push_back({0, 0, 0});
  soup.corners.push_back({0.5, 0.5, 0.5});
  soup.corners.push_back({1, 1, 1});  // collinear
  soup.material.push_back(0);
  VoxelizeOptions options;
  options.level = 5;
  VoxelizeStats stats;
  voxelize(soup, options, "mesh", &stats);
  EXPECT_EQ(stats.skipped_degenerate, 1u);
}

TEST(DegenerateInput, TrianglesWithNaNOrInfCornersAreSkippedAndCounted) {
  TriangleSoup soup = icosphere({0, 0, 0}, 1, 1);
  const VoxelSet clean = [&] {
    VoxelizeOptions options;
    options.level = 5;
    return voxel_set(voxelize(soup, options, "mesh"));
  }();
  soup.corners.push_back({NAN, 0, 0});
  soup.corners.push_back({0, 1, 0});
  soup.corners.push_back({0, 0, 1});
  soup.corners.push_back({INFINITY, 0, 0});
  soup.corners.push_back({0, 1, 0});
  soup.corners.push_back({0, 0, 1});
  soup.material.insert(soup.material.end(), {0, 0});
  VoxelizeOptions options;
  options.level = 5;
  VoxelizeStats stats;
  const VoxelGridSet grids = voxelize(soup, options, "mesh", &stats);
  EXPECT_EQ(stats.skipped_non_finite, 2u);
  EXPECT_EQ(voxel_set(grids), clean);
}

}  // namespace
}  // namespace vxp::test
