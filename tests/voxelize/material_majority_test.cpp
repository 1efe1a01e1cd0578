// The material of a voxel shared by several materials (issue 24): the one covering most of the cell (the summed
// area of its parts), never a blend and not the largest single part; uv comes from that material's largest part.
// Triangles written here inside one cell of an explicit grid, so every area is known exactly.
#include <gtest/gtest.h>

#include "analytic_meshes.h"
#include "test_support.h"

namespace vxp::test {
namespace {

// The unit cell [0, 1]^3 of a level-2 grid at the origin: the triangles below lie strictly inside it.
VoxelizeOptions one_cell_grid() {
  VoxelizeOptions options;
  options.grid = GridTransform{2, {0.0, 0.0, 0.0}, 1.0};
  return options;
}

struct Cell {
  TriangleSoup soup;
  void add(const std::array<glm::dvec3, 3>& corners, std::int32_t material, glm::vec2 uv) {
    for (const auto& c : corners) {
      soup.corners.push_back({c.x, c.y, c.z});
      soup.uvs.push_back({uv.x, uv.y});
    }
    soup.material.push_back(material);
  }
  // A horizontal right triangle of legs 0.8 x 0.5 (area 0.2) at height z.
  void add_a(double z, glm::vec2 uv) { add({{{0.1, 0.1, z}, {0.9, 0.1, z}, {0.1, 0.6, z}}}, 0, uv); }
  // A vertical right triangle of legs 0.8 x 0.8 (area 0.32) in the plane x = 0.5.
  void add_b(glm::vec2 uv) { add({{{0.5, 0.1, 0.1}, {0.5, 0.9, 0.1}, {0.5, 0.1, 0.9}}}, 1, uv); }
  Cell() {
    Material a, b;
    a.name = "a";
    b.name = "b";
    a.base_color_factor = {1, 0, 0};
    b.base_color_factor = {0, 0, 1};
    soup.materials = {a, b};
  }
};

struct Voxel {
  int material;
  openvdb::Vec3f uv;
  std::uint64_t count;
};
Voxel voxelize_cell(const TriangleSoup& soup) {
  const VoxelGridSet grids = voxelize(soup, one_cell_grid(), "cell");
  const openvdb::Coord origin(0, 0, 0);
  return {grids.material->tree().getValue(origin), grids.uv->tree().getValue(origin),
          grids.surface->activeVoxelCount()};
}

TEST(MaterialMajority, TwoSmallerPartsOfOneMaterialOutweighTheLargestPartOfAnother) {
  Cell cell;
  cell.add_b({0.75f, 0.75f});       // 0.32 of material 1: the largest part
  cell.add_a(0.3, {0.25f, 0.25f});  // 0.2 + 0.2 = 0.4 of material 0
  cell.add_a(0.7, {0.25f, 0.5f});
  const Voxel v = voxelize_cell(cell.soup);
  ASSERT_EQ(v.count, 1u);
  EXPECT_EQ(v.material, 0);
  // uv from material 0's own largest part (the first of its two equal ones), not from material 1's larger one.
  EXPECT_NEAR(v.uv.x(), 0.25f, 1e-6);
  EXPECT_NEAR(v.uv.y(), 0.25f, 1e-6);
}

TEST(MaterialMajority, OneSmallerPartLosesToTheLargerArea) {
  Cell cell;
  cell.add_a(0.3, {0.25f, 0.25f});  // 0.2 of material 0, first in triangle order
  cell.add_b({0.75f, 0.75f});       // 0.32 of material 1
  const Voxel v = voxelize_cell(cell.soup);
  ASSERT_EQ(v.count, 1u);
  EXPECT_EQ(v.material, 1);
  EXPECT_NEAR(v.uv.x(), 0.75f, 1e-6);
}

TEST(MaterialMajority, TheChoiceDoesNotDependOnTriangleOrder) {
  // The same three parts in the other orders: material 0 covers most of the cell in each.
  for (int order = 0; order < 3; ++order) {
    Cell cell;
    for (int k = 0; k < 3; ++k) {
      const int part = (k + order) % 3;
      if (part == 0) cell.add_b({0.75f, 0.75f});
      if (part == 1) cell.add_a(0.3, {0.25f, 0.25f});
      if (part == 2) cell.add_a(0.7, {0.25f, 0.25f});
    }
    EXPECT_EQ(voxelize_cell(cell.soup).material, 0) << "order " << order;
  }
}

TEST(MaterialMajority, TheColourIsStillTheAreaWeightedBlend) {
  // Only the material is a majority choice: the albedo stays the area-weighted mean of the parts' colours.
  Cell cell;
  cell.add_b({0.75f, 0.75f});
  cell.add_a(0.3, {0.25f, 0.25f});
  cell.add_a(0.7, {0.25f, 0.25f});
  const VoxelGridSet grids = voxelize(cell.soup, one_cell_grid(), "cell");
  const openvdb::Vec3f albedo = grids.albedo->tree().getValue(openvdb::Coord(0, 0, 0));
  EXPECT_NEAR(albedo.x(), 0.4 / 0.72, 1e-5);
  EXPECT_NEAR(albedo.z(), 0.32 / 0.72, 1e-5);
}

}  // namespace
}  // namespace vxp::test
