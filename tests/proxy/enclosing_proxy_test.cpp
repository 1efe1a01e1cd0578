// The meshed proxy of a coarse level (enclosing_proxy.h) and the decimation that keeps enclosure
// (enclosing_decimation.h): closed, enclosing (the exact check and, independently, winding numbers at every voxel
// corner), decimated to its target.
#include <gtest/gtest.h>

#include <cmath>

#include "../voxelize/analytic_meshes.h"
#include "proxy_test_support.h"
#include "tools/proxy/enclosing_decimation.h"
#include "tools/proxy/enclosing_proxy.h"
#include "tools/proxy/enclosure_check.h"
#include "vxp/formats/error.h"

using namespace vxp;

namespace {

std::vector<std::uint64_t> finest_cells(const TriangleSoup& soup, std::uint32_t level) {
  VoxelizeOptions options;
  options.level = level;
  return test::voxel_levels(voxelize(soup, options, "shape")).codes[level];
}

}  // namespace

TEST(MeshedProxy, ASpheresProxyEnclosesEveryVoxelCornerAndMeetsItsTarget) {
  const auto cells = finest_cells(test::icosphere({0, 0, 0}, 1.0, 5), 6);
  MeshedProxyReport report;
  const ProxyMesh proxy = build_meshed_proxy(cells, 6, {.target_triangles = 600}, &report);
  EXPECT_TRUE(is_closed_and_consistently_oriented(proxy));
  EXPECT_GT(signed_volume(proxy), 0);
  EXPECT_TRUE(report.decimation.target_met);
  EXPECT_LE(proxy.triangles.size(), 600u);
  EXPECT_GT(report.decimation.collapses, 0u);
  EXPECT_TRUE(check_enclosure(proxy, LevelOccupancy(6, cells)).encloses());
  EXPECT_EQ(test::corners_outside(proxy, cells, 6, cells.size()), 0u);
}

// An axis-aligned box is where uniform meshing hurts most (large flat faces of tiny quads): the adaptive mesh must
// start the decimation with far fewer triangles and end as tight.
TEST(MeshedProxy, AnAxisAlignedBoxIsMeshedAdaptivelyAndEndsAsTightAsUniformly) {
  const auto cells = finest_cells(test::box({-0.8, -0.7, -0.6}, {0.8, 0.7, 0.6}), 6);
  MeshedProxyReport adaptive, uniform;
  const ProxyMesh proxy = build_meshed_proxy(cells, 6, {.target_triangles = 500}, &adaptive);
  const ProxyMesh full = build_meshed_proxy(cells, 6, {.target_triangles = 0, .mesh_adaptivity = 0}, &uniform);
  EXPECT_EQ(adaptive.mesh_adaptivity, ProxyOptions{}.mesh_adaptivity);
  EXPECT_EQ(uniform.mesh_adaptivity, 0.0);
  EXPECT_LT(adaptive.triangles_meshed * 3, uniform.triangles_meshed);
  EXPECT_EQ(adaptive.margin, uniform.margin);
  EXPECT_LT(signed_volume(proxy), signed_volume(full) * 1.03);
  EXPECT_TRUE(check_enclosure(proxy, LevelOccupancy(6, cells)).encloses());
  EXPECT_EQ(test::corners_outside(proxy, cells, 6, cells.size()), 0u);
}

// Decimating a finely tessellated box around a block of cells all the way down: every collapse it takes keeps
// the block inside, so where the target cannot be met without cutting in, it stops short and says so.
TEST(EnclosingDecimation, ACollapseThatWouldCutIntoTheCellsIsRefused) {
  const auto cells = test::block_cells(16, 48);
  const LevelOccupancy occupancy(6, cells);
  // A box just outside the block, each face cut into a grid of triangles, so that there is much to collapse.
  ProxyMesh fine = test::box_in_cells(6, 15.6, 48.4);
  for (int round = 0; round < 3; ++round) {
    ProxyMesh next;
    next.positions = fine.positions;
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = std::minmax(a, b);
      if (auto it = mid.find(key); it != mid.end()) return it->second;
      const auto& p = next.positions[a];
      const auto& q = next.positions[b];
      next.positions.push_back({(p[0] + q[0]) / 2, (p[1] + q[1]) / 2, (p[2] + q[2]) / 2});
      return mid[key] = std::uint32_t(next.positions.size() - 1);
    };
    for (const auto& t : fine.triangles) {
      const std::uint32_t m0 = midpoint(t[0], t[1]), m1 = midpoint(t[1], t[2]), m2 = midpoint(t[2], t[0]);
      next.triangles.push_back({t[0], m0, m2});
      next.triangles.push_back({m0, t[1], m1});
      next.triangles.push_back({m2, m1, t[2]});
      next.triangles.push_back({m0, m1, m2});
    }
    fine = std::move(next);
  }
  ASSERT_EQ(fine.triangles.size(), 12u * 64u);
  ASSERT_TRUE(check_enclosure(fine, occupancy).encloses());
  DecimationReport report;
  const ProxyMesh coarse = decimate_enclosing(fine, occupancy, 12, &report);
  EXPECT_TRUE(check_enclosure(coarse, occupancy).encloses());
  EXPECT_EQ(report.triangles, coarse.triangles.size());
  EXPECT_EQ(report.triangles_before, fine.triangles.size());
  EXPECT_LT(coarse.triangles.size(), fine.triangles.size() / 4);
  EXPECT_EQ(report.target_met, coarse.triangles.size() <= 12);
  EXPECT_EQ(test::corners_outside(coarse, cells, 6, 2000), 0u);
}

TEST(MeshedProxy, NoCellsIsBadInput) { EXPECT_THROW(build_meshed_proxy({}, 5, {}), Error); }
