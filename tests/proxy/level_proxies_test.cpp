// Every level's proxy (level_proxies.h) on analytic shapes and the Bunny: each encloses its level's cells (the
// stage's exact check, and independently generalized winding numbers at cell corners), stays close to them, and
// keeps the shape's topology; the meshed level's decimation meets its target.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <filesystem>

#include "../voxelize/analytic_meshes.h"
#include "proxy_test_support.h"
#include "tools/mesh_import/mesh_import.h"
#include "tools/proxy/enclosing_proxy.h"
#include "tools/proxy/level_proxies.h"
#include "vxp/formats/error.h"

using namespace vxp;

namespace {

VoxelGridSet voxelized(const TriangleSoup& soup, std::uint32_t level, const std::string& name) {
  VoxelizeOptions options;
  options.level = level;
  return voxelize(soup, options, name);
}

// Every level encloses, by the stage's check and by winding numbers at the corners of sampled cells.
void expect_every_level_encloses(const std::vector<LevelProxy>& proxies, const test::VoxelLevels& levels) {
  ASSERT_EQ(proxies.size(), levels.codes.size());
  for (const auto& p : proxies) {
    SCOPED_TRACE("level " + std::to_string(p.level) + " (" + p.method + ")");
    EXPECT_TRUE(p.enclosure.encloses());
    EXPECT_EQ(p.enclosure.cells_checked, levels.codes[p.level].size());
    EXPECT_TRUE(is_closed_and_consistently_oriented(p.mesh));
    EXPECT_EQ(test::corners_outside(p.mesh, levels.codes[p.level], p.level, 400), 0u);
  }
}

ProxyOptions with_gap() {
  ProxyOptions options;
  options.measure_gap = true;
  return options;
}

}  // namespace

TEST(LevelProxies, EveryLevelOfASphereEnclosesItsCellsAndStaysWithinAFewCells) {
  const auto levels = test::voxel_levels(voxelized(test::icosphere({0, 0, 0}, 1.0, 5), 8, "sphere"));
  const auto proxies = build_level_proxies(levels.spans(), with_gap());
  expect_every_level_encloses(proxies, levels);
  for (std::uint32_t l = 0; l <= 6; ++l) EXPECT_EQ(proxies[l].method, "meshed");
  for (std::uint32_t l = 7; l <= 8; ++l) {
    SCOPED_TRACE("level " + std::to_string(l));
    EXPECT_EQ(proxies[l].method, "tightened");
    ASSERT_TRUE(proxies[l].gap.has_value());
    // A smooth convex shape: the typical ray starts a cell or two before the voxels, and none far from them.
    EXPECT_LT(proxies[l].gap->front.median, 2.5);
    EXPECT_LT(proxies[l].gap->front.mean, 3.0);
    EXPECT_LT(proxies[l].gap->front.p95, 6.0);
    EXPECT_EQ(proxies[l].gap->entries_inside_voxels, 0u);
  }
}

// What the tightening buys over one coarse proxy for every level (the first version: level 6 for all): at level 8
// the level-6 proxy leaves about four times the gap.
TEST(LevelProxies, TheTightenedProxyOfAFineLevelLeavesAFractionOfTheCoarseProxysGap) {
  const auto levels = test::voxel_levels(voxelized(test::icosphere({0, 0, 0}, 1.0, 5), 8, "sphere"));
  const auto proxies = build_level_proxies(levels.spans(), {});
  const LevelOccupancy finest(8, levels.codes[8]);
  const ProxyGap coarse = measure_proxy_gap(proxies[6].mesh, finest);
  const ProxyGap tight = measure_proxy_gap(proxies[8].mesh, finest);
  EXPECT_LT(tight.front.mean * 2.5, coarse.front.mean);
  EXPECT_LT(tight.miss.count, coarse.miss.count);
}

// The hole is 1.3 wide in a cube of about 2.8: at level 5 (32 cells) it is wider than the closing and margin of
// a meshed level (2 + 1 cells on each side); at level 4 and below it is closed.
TEST(LevelProxies, ATorusKeepsItsHoleFromLevel5On) {
  const VoxelGridSet grids = voxelized(test::torus(1.0, 0.35, 96, 48), 8, "torus");
  const auto levels = test::voxel_levels(grids);
  const auto proxies = build_level_proxies(levels.spans(), {});
  expect_every_level_encloses(proxies, levels);
  const auto centre = grids.grid.object_to_voxel({0, 0, 0});
  const double h = 2.0 / 256;
  for (std::uint32_t l = 5; l < proxies.size(); ++l)
    EXPECT_LT(winding_number(proxies[l].mesh, {centre[0] * h - 1, centre[1] * h - 1, centre[2] * h - 1}), 0.5)
        << "level " << l;
}

TEST(LevelProxies, ARotatedBoxEnclosesItsCellsAtEveryLevel) {
  const auto levels = test::voxel_levels(
      voxelized(test::box({-0.8, -0.7, -0.6}, {0.8, 0.7, 0.6}, test::rotation_xyz(0.3, 0.5, 0.2)), 8, "box"));
  expect_every_level_encloses(build_level_proxies(levels.spans(), {}), levels);
}

// The Bunny (npm bunny@1.0.1, fetched by scripts/fetch-model bunny) at level 9, where the first version's
// decimation fell back to the undecimated mesh (23,436 triangles for a target of 2,000): the meshed levels now
// meet the target, and every tightened level stays within its budget (the target doubled per level).
TEST(LevelProxies, TheBunnysMeshedLevelsMeetTheirTargetAndEveryLevelEncloses) {
  const auto path = std::filesystem::path(VXP_SOURCE_DIR) / "data/models/bunny.obj";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "data/models/bunny.obj is absent: run scripts/fetch-model bunny";
  const auto levels = test::voxel_levels(voxelized(import_mesh(path), 9, "bunny"));
  const ProxyOptions options;
  const auto proxies = build_level_proxies(levels.spans(), options);
  expect_every_level_encloses(proxies, levels);
  for (const auto& p : proxies) {
    SCOPED_TRACE("level " + std::to_string(p.level));
    if (p.meshed) {
      EXPECT_TRUE(p.meshed->decimation.target_met);
      EXPECT_LE(p.mesh.triangles.size(), options.target_triangles);
    } else {
      EXPECT_EQ(p.method, "tightened");
      EXPECT_LE(p.mesh.triangles.size(), std::size_t(options.target_triangles) << (p.level - options.proxy_level));
    }
  }
  EXPECT_GT(proxies[6].meshed->decimation.triangles_before, 4 * options.target_triangles);
}

TEST(LevelProxies, TheSameCellsGiveTheSameProxiesOnAnyThreadCount) {
  const auto levels = test::voxel_levels(voxelized(test::torus(1.0, 0.35, 96, 48), 8, "torus"));
  const auto parallel = build_level_proxies(levels.spans(), {});
  std::vector<LevelProxy> serial;
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    serial = build_level_proxies(levels.spans(), {});
  }
  ASSERT_EQ(serial.size(), parallel.size());
  for (std::size_t l = 0; l < serial.size(); ++l) {
    EXPECT_EQ(serial[l].mesh.positions, parallel[l].mesh.positions) << "level " << l;
    EXPECT_EQ(serial[l].mesh.triangles, parallel[l].mesh.triangles) << "level " << l;
  }
}

TEST(LevelProxies, AnObjectWithoutVoxelsIsBadInput) {
  const std::vector<std::uint64_t> none;
  const std::vector<std::span<const std::uint64_t>> levels = {none};
  EXPECT_THROW(build_level_proxies(levels, {}), Error);
}
