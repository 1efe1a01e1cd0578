// The proxy encloses every voxel: each corner of each finest voxel has winding number >= 1/2 (inside or
// on), computed independently of the stage's own enclosure check; the mesh is closed and oriented.
#include <gtest/gtest.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <set>

#include "../voxelize/analytic_meshes.h"
#include "test_support.h"
#include "tools/proxy/enclosing_proxy.h"
#include "tools/svo/package_sections.h"
#include "tools/svo/package_stages.h"
#include "vxp/formats/error.h"

using namespace vxp;

namespace {

std::vector<PointRecord> finest_records(const VoxelGridSet& grids) {
  const SparseVoxelOctree svo = octree_of(grids);
  return lod_point_records(svo.levels[svo.finest_level]);
}

// Every corner of every voxel, in normalized coordinates, has winding number >= 1/2 (inside or on).
void expect_encloses_every_corner(const ProxyMesh& proxy, std::span<const PointRecord> points, std::uint32_t level) {
  std::set<std::array<std::uint32_t, 3>> corners;
  for (const auto& p : points)
    for (std::uint32_t k = 0; k < 8; ++k) corners.insert({p.x + (k & 1u), p.y + (k >> 1 & 1u), p.z + (k >> 2)});
  const double h = 2.0 / (1u << level);
  std::vector<std::array<std::uint32_t, 3>> list(corners.begin(), corners.end());
  std::atomic<std::uint64_t> outside{0};
  tbb::parallel_for(std::size_t(0), list.size(), [&](std::size_t i) {
    const auto& c = list[i];
    if (winding_number(proxy, {c[0] * h - 1, c[1] * h - 1, c[2] * h - 1}) < 0.5 - 1e-9) ++outside;
  });
  EXPECT_EQ(outside.load(), 0u) << "of " << list.size() << " corners";
}

ProxyMesh cube() {
  ProxyMesh m;
  for (int i = 0; i < 8; ++i) m.positions.push_back({i & 1 ? 1.f : -1.f, i & 2 ? 1.f : -1.f, i & 4 ? 1.f : -1.f});
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

}  // namespace

TEST(WindingNumber, IsOneInsideAndZeroOutsideEvenNextToAFace) {
  const ProxyMesh m = cube();
  EXPECT_NEAR(winding_number(m, {0, 0, 0}), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(m, {0.9, -0.9, 0.5}), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(m, {3, 0, 0}), 0.0, 1e-12);
  EXPECT_NEAR(winding_number(m, {1 - 1e-9, 0.2, 0.3}), 1.0, 1e-6);
  EXPECT_NEAR(winding_number(m, {1 + 1e-9, 0.2, 0.3}), 0.0, 1e-6);
  EXPECT_GT(signed_volume(m), 0);
  EXPECT_NEAR(signed_volume(m), 8.0, 1e-9);
  EXPECT_TRUE(is_closed_and_consistently_oriented(m));
  ProxyMesh open = m;
  open.triangles.pop_back();
  EXPECT_FALSE(is_closed_and_consistently_oriented(open));
  ProxyMesh flipped = m;
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_FALSE(is_closed_and_consistently_oriented(flipped));
}

TEST(EnclosingProxy, ASpheresProxyEnclosesEveryVoxelCornerAndIsClosed) {
  VoxelizeOptions options;
  options.level = 6;
  const VoxelGridSet grids = voxelize(test::icosphere({0, 0, 0}, 1.0, 5), options, "sphere");
  const auto points = finest_records(grids);
  ProxyReport report;
  const ProxyMesh proxy = build_enclosing_proxy(points, 6, {.proxy_level = 5, .target_triangles = 600}, &report);
  EXPECT_TRUE(is_closed_and_consistently_oriented(proxy));
  EXPECT_GT(signed_volume(proxy), 0);
  EXPECT_LE(report.triangles, 800u) << "decimation should reach near the target";
  EXPECT_TRUE(report.decimated);
  expect_encloses_every_corner(proxy, points, 6);
  // Tightness: a solid proxy at least the sphere's volume, and not much more (a cell or two around it).
  const double sphere = 4.0 / 3.0 * M_PI * std::pow(1.0 / (grids.grid.voxel_size * 32), 3);
  EXPECT_LT(report.volume / sphere, 2.0);
  EXPECT_GT(report.volume / sphere, 1.0);
}

TEST(EnclosingProxy, ATorusProxyKeepsTheHoleAndEnclosesEveryVoxelCorner) {
  VoxelizeOptions options;
  options.level = 6;
  const VoxelGridSet grids = voxelize(test::torus(1.0, 0.35, 96, 48), options, "torus");
  const auto points = finest_records(grids);
  const ProxyMesh proxy = build_enclosing_proxy(points, 6, {.proxy_level = 6, .target_triangles = 1500});
  EXPECT_TRUE(is_closed_and_consistently_oriented(proxy));
  expect_encloses_every_corner(proxy, points, 6);
  // The hole of the torus stays open: its centre is outside the proxy.
  const auto centre = grids.grid.object_to_voxel({0, 0, 0});
  const double h = 2.0 / 64;
  EXPECT_LT(winding_number(proxy, {centre[0] * h - 1, centre[1] * h - 1, centre[2] * h - 1}), 0.5);
}

// An axis-aligned box is where uniform meshing hurts most (large flat faces of tiny quads, every one a collapse the
// Hausdorff bound re-checks): the adaptive mesh must start the decimation much smaller and end as tight, enclosing.
TEST(EnclosingProxy, AnAxisAlignedBoxIsMeshedAdaptivelyAndEndsAsTightAsUniformly) {
  VoxelizeOptions options;
  options.level = 6;
  const VoxelGridSet grids = voxelize(test::box({-0.8, -0.7, -0.6}, {0.8, 0.7, 0.6}), options, "box");
  const auto points = finest_records(grids);
  ProxyReport adaptive, uniform;
  const ProxyMesh proxy = build_enclosing_proxy(points, 6, {.proxy_level = 6, .target_triangles = 500}, &adaptive);
  // Undecimated, uniformly meshed: the most faithful mesh of the dilated cells (and its decimation is the slow case).
  build_enclosing_proxy(points, 6, {.proxy_level = 6, .target_triangles = 0, .mesh_adaptivity = 0}, &uniform);
  EXPECT_EQ(adaptive.mesh_adaptivity, ProxyOptions{}.mesh_adaptivity);
  EXPECT_EQ(uniform.mesh_adaptivity, 0.0);
  EXPECT_LT(adaptive.triangles_before_decimation * 3, uniform.triangles_before_decimation);
  EXPECT_TRUE(adaptive.decimated);
  EXPECT_EQ(adaptive.margin, uniform.margin);
  EXPECT_LT(adaptive.volume, uniform.volume * 1.01);
  EXPECT_GT(adaptive.volume, uniform.volume * 0.97);
  EXPECT_TRUE(is_closed_and_consistently_oriented(proxy));
  expect_encloses_every_corner(proxy, points, 6);
}

TEST(EnclosingProxy, NoPointsIsBadInput) { EXPECT_THROW(build_enclosing_proxy({}, 5, {}), Error); }
