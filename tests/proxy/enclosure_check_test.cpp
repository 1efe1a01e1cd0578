// The exact enclosure check (enclosure_check.h) on cases whose answer is known: a box around a block of cells,
// the same box touching them, a vertex pushed into one, a voxel left outside, the box inside out, a hole.
#include <gtest/gtest.h>

#include <algorithm>

#include "proxy_test_support.h"
#include "tools/proxy/enclosing_proxy.h"
#include "tools/proxy/enclosure_check.h"

using namespace vxp;

namespace {

constexpr std::uint32_t kLevel = 6;

ProxyMesh cube() { return test::box_in_cells(1, 0, 2); }  // [-1, 1]^3

}  // namespace

TEST(WindingNumber, IsOneInsideAndZeroOutsideEvenNextToAFace) {
  const ProxyMesh m = cube();
  EXPECT_NEAR(winding_number(m, {0, 0, 0}), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(m, {0.9, -0.9, 0.5}), 1.0, 1e-12);
  EXPECT_NEAR(winding_number(m, {3, 0, 0}), 0.0, 1e-12);
  EXPECT_NEAR(winding_number(m, {1 - 1e-9, 0.2, 0.3}), 1.0, 1e-6);
  EXPECT_NEAR(winding_number(m, {1 + 1e-9, 0.2, 0.3}), 0.0, 1e-6);
  EXPECT_NEAR(signed_volume(m), 8.0, 1e-9);
}

TEST(EnclosureCheck, ClosedMeansEveryEdgeOnceEachWay) {
  const ProxyMesh m = cube();
  EXPECT_TRUE(is_closed_and_consistently_oriented(m));
  ProxyMesh open = m;
  open.triangles.pop_back();
  EXPECT_FALSE(is_closed_and_consistently_oriented(open));
  ProxyMesh flipped = m;
  std::swap(flipped.triangles[0][1], flipped.triangles[0][2]);
  EXPECT_FALSE(is_closed_and_consistently_oriented(flipped));
}

// The box's corners and face diagonals run exactly through column centres (x + 0.5, y + 0.5): each centre on an
// edge or corner must be counted once, or the cells behind it would read a winding number of 0 or 2.
TEST(EnclosureCheck, ABoxHalfACellAroundABlockEnclosesEveryCell) {
  const auto cells = test::block_cells(16, 48);
  const LevelOccupancy occupancy(kLevel, cells);
  const EnclosureReport r = check_enclosure(test::box_in_cells(kLevel, 15.5, 48.5), occupancy);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.triangles_touching, 0u);
  EXPECT_EQ(r.cells_checked, 32u * 32u * 32u);
  EXPECT_EQ(r.cells_outside, 0u);
  EXPECT_TRUE(r.encloses());
}

TEST(EnclosureCheck, ABoxOnTheCellsFacesTouchesThem) {
  const auto cells = test::block_cells(16, 48);
  const LevelOccupancy occupancy(kLevel, cells);
  const EnclosureReport r = check_enclosure(test::box_in_cells(kLevel, 16, 48), occupancy);
  EXPECT_EQ(r.triangles_touching, 12u);  // the cells are closed cubes: a face on a face meets them
  EXPECT_FALSE(r.encloses());
  EXPECT_EQ(r.cells_checked, 0u);  // part 3 is not decided without part 2
  // Within the clearance, too: a millionth of a cell is not enough room.
  EXPECT_FALSE(check_enclosure(test::box_in_cells(kLevel, 16 - 1e-7, 48 + 1e-7), occupancy).encloses());
}

TEST(EnclosureCheck, AVertexPushedIntoACellIsFound) {
  const auto cells = test::block_cells(16, 48);
  const LevelOccupancy occupancy(kLevel, cells);
  ProxyMesh box = test::box_in_cells(kLevel, 15.5, 48.5);
  // Corner 7 (the maximum corner) moved to the centre of cell (40, 40, 40).
  const float p = float(40.5 * std::ldexp(1.0, 1 - int(kLevel)) - 1.0);
  box.positions[7] = {p, p, p};
  const EnclosureReport r = check_enclosure(box, occupancy);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.triangles_touching, 3u);  // the three triangles at that corner
  EXPECT_FALSE(r.encloses());
}

TEST(EnclosureCheck, AVoxelOutsideTheProxyIsFoundByItsWindingNumber) {
  auto cells = test::block_cells(16, 48);
  const std::vector<glm::u32vec3> speck = {{3, 3, 3}};
  const auto lone = test::cells_of(speck);
  cells.insert(cells.end(), lone.begin(), lone.end());
  std::sort(cells.begin(), cells.end());
  const LevelOccupancy occupancy(kLevel, cells);
  const EnclosureReport r = check_enclosure(test::box_in_cells(kLevel, 15.5, 48.5), occupancy);
  EXPECT_EQ(r.triangles_touching, 0u);  // the speck is far from every triangle...
  EXPECT_EQ(r.cells_outside, 1u);       // ...and outside
  EXPECT_FALSE(r.encloses());
}

TEST(EnclosureCheck, AnInsideOutProxyLeavesEveryCellOutside) {
  const auto cells = test::block_cells(16, 48);
  const LevelOccupancy occupancy(kLevel, cells);
  ProxyMesh box = test::box_in_cells(kLevel, 15.5, 48.5);
  for (auto& t : box.triangles) std::swap(t[1], t[2]);
  const EnclosureReport r = check_enclosure(box, occupancy);
  EXPECT_TRUE(r.closed);
  EXPECT_EQ(r.cells_outside, 32u * 32u * 32u);  // winding number -1 everywhere inside
}

TEST(EnclosureCheck, ABoxWithAHoleIsRefused) {
  const auto cells = test::block_cells(16, 48);
  const LevelOccupancy occupancy(kLevel, cells);
  ProxyMesh box = test::box_in_cells(kLevel, 15.5, 48.5);
  box.triangles.erase(box.triangles.begin());
  EXPECT_FALSE(check_enclosure(box, occupancy).encloses());
}
