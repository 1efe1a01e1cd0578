// The gap measure (proxy_gap.h) against answers worked out by hand: a box a margin d around a block of cells.
#include <gtest/gtest.h>

#include <cmath>

#include "proxy_test_support.h"
#include "tools/proxy/proxy_gap.h"

using namespace vxp;

namespace {

constexpr std::uint32_t kLevel = 6;
constexpr double kMargin = 2.5;  // cells between the box and the block on every side

ProxyGap gap_along(const glm::dvec3& direction) {
  const auto cells = test::block_cells(16, 48);
  const LevelOccupancy occupancy(kLevel, cells);
  GapOptions options;
  options.directions = {direction};
  options.rays_per_axis = 64;
  return measure_proxy_gap(test::box_in_cells(kLevel, 16 - kMargin, 48 + kMargin), occupancy, options);
}

}  // namespace

// Along an axis every ray that meets the block crosses exactly the margin before it and after it, and every
// ray through the margin alone crosses the whole box (32 + 2 margins) in vain.
TEST(ProxyGap, AlongAnAxisEveryRayCrossesExactlyTheMargin) {
  const ProxyGap gap = gap_along({1, 0, 0});
  EXPECT_EQ(gap.rays, 64u * 64u);
  EXPECT_EQ(gap.rays_entering, gap.rays);  // the rays cover the box's projection
  EXPECT_EQ(gap.rays_hitting + gap.miss.count, gap.rays_entering);
  EXPECT_EQ(gap.entries_inside_voxels, 0u);
  // The block covers (32 / 37)^2 of the box's face.
  EXPECT_NEAR(double(gap.rays_hitting) / double(gap.rays), (32.0 / 37) * (32.0 / 37), 0.04);
  EXPECT_NEAR(gap.front.mean, kMargin, 1e-9);
  EXPECT_NEAR(gap.front.max, kMargin, 1e-9);
  EXPECT_NEAR(gap.back.mean, kMargin, 1e-9);
  EXPECT_NEAR(gap.miss.mean, 32 + 2 * kMargin, 1e-9);
  EXPECT_NEAR(gap.miss.max, 32 + 2 * kMargin, 1e-9);
}

// Along a cube diagonal each ray enters the box through the face of the axis where it starts lowest, and the
// block through the same face, the margin further along that axis: d sqrt(3) along the ray, for every ray.
TEST(ProxyGap, AlongADiagonalTheGapIsTheMarginOverTheCosine) {
  const ProxyGap gap = gap_along({1, 1, 1});
  EXPECT_GT(gap.rays_hitting, 1000u);
  EXPECT_NEAR(gap.front.mean, kMargin * std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(gap.front.max, kMargin * std::sqrt(3.0), 1e-9);
  EXPECT_NEAR(gap.back.mean, kMargin * std::sqrt(3.0), 1e-9);
}

// A proxy that cuts into the block lets rays start inside a voxel: counted, with a gap of 0.
TEST(ProxyGap, EntriesInsideAVoxelAreCounted) {
  const auto cells = test::block_cells(16, 48);
  const LevelOccupancy occupancy(kLevel, cells);
  GapOptions options;
  options.directions = {{0, 0, 1}};
  const ProxyGap gap = measure_proxy_gap(test::box_in_cells(kLevel, 20, 44), occupancy, options);
  EXPECT_EQ(gap.entries_inside_voxels, gap.rays_hitting);
  EXPECT_EQ(gap.front.max, 0.0);
}
