// build-svo against brute force: occupancy, counts and pre-filtered attributes of every level.
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <map>
#include <random>
#include <set>

#include "sphere_voxels.h"
#include "tools/svo/sparse_voxel_octree.h"
#include "vxp/formats/error.h"

using namespace vxp;

namespace {

using test::sphere_voxels;

using Cell = std::tuple<std::uint32_t, std::uint32_t, std::uint32_t>;

}  // namespace

TEST(SparseVoxelOctree, EachLevelIsTheOrReductionOfTheNextAndCountsMatchBruteForce) {
  const std::uint32_t L = 6;
  const auto voxels = sphere_voxels(L);
  const SparseVoxelOctree svo = build_svo(voxels, L);
  ASSERT_EQ(svo.levels.size(), L + 1);
  // Brute force: the cells of each level are the finest cells shifted right.
  for (std::uint32_t level = 0; level <= L; ++level) {
    std::set<Cell> expected;
    for (const auto& v : voxels)
      expected.insert({v.cell.x >> (L - level), v.cell.y >> (L - level), v.cell.z >> (L - level)});
    std::set<Cell> actual;
    for (auto code : svo.levels[level].codes) {
      const auto c = morton_decode(code);
      actual.insert({c.x, c.y, c.z});
    }
    EXPECT_EQ(actual, expected) << "level " << level;
    EXPECT_EQ(svo.voxel_count(level), expected.size());
    EXPECT_TRUE(std::is_sorted(svo.levels[level].codes.begin(), svo.levels[level].codes.end()));
  }
  EXPECT_EQ(svo.voxel_count(0), 1u);
}

TEST(SparseVoxelOctree, ChildMasksNameExactlyTheOccupiedChildrenInOrder) {
  const std::uint32_t L = 5;
  const SparseVoxelOctree svo = build_svo(sphere_voxels(L), L);
  for (std::uint32_t level = 0; level < L; ++level) {
    const auto& parent = svo.levels[level];
    const auto& child = svo.levels[level + 1];
    ASSERT_EQ(parent.child_masks.size(), parent.codes.size());
    std::size_t first = 0;
    for (std::size_t i = 0; i < parent.codes.size(); ++i) {
      const int n = std::popcount(parent.child_masks[i]);
      ASSERT_GT(n, 0);
      int k = 0;
      for (int c = 0; c < 8; ++c) {
        if (parent.child_masks[i] & (1 << c)) {
          EXPECT_EQ(child.codes[first + k++], parent.codes[i] * 8 + c);
        }
      }
      first += n;
    }
    EXPECT_EQ(first, child.codes.size());
  }
}

TEST(SparseVoxelOctree, AttributesArePrefilteredAsABruteForceComputesThem) {
  const std::uint32_t L = 6;
  const auto voxels = sphere_voxels(L);
  const SparseVoxelOctree svo = build_svo(voxels, L);
  for (std::uint32_t level = 0; level < L; ++level) {
    std::map<Cell, std::pair<glm::dvec3, glm::dvec3>> sums;  // normal sum, albedo sum
    std::map<Cell, int> counts;
    for (const auto& v : voxels) {
      Cell c{v.cell.x >> (L - level), v.cell.y >> (L - level), v.cell.z >> (L - level)};
      sums[c].first += glm::dvec3(v.normal);
      sums[c].second += glm::dvec3(v.albedo);
      counts[c] += 1;
    }
    const auto& lv = svo.levels[level];
    for (std::size_t i = 0; i < lv.codes.size(); ++i) {
      const auto m = morton_decode(lv.codes[i]);
      const Cell c{m.x, m.y, m.z};
      ASSERT_EQ(lv.cells[i].weight, std::uint32_t(counts[c]));
      const glm::dvec3 mean_albedo = sums[c].second / double(counts[c]);
      EXPECT_NEAR(lv.cells[i].albedo().r, mean_albedo.r, 1e-4);
      EXPECT_NEAR(lv.cells[i].albedo().b, mean_albedo.b, 1e-4);
      // The sphere has no thin sheets: the normal is the mean of the finest normals (except at the root,
      // where they cancel and the heaviest child's normal stands in).
      if (glm::length(sums[c].first) >= 0.25 * counts[c]) {
        const glm::dvec3 expected = glm::normalize(sums[c].first);
        EXPECT_GT(glm::dot(glm::dvec3(lv.cells[i].normal()), expected), 0.99999) << "level " << level;
      }
    }
  }
}

TEST(SparseVoxelOctree, UvAndMaterialComeFromTheHeaviestChild) {
  // Parent (0,0,0) at level 0 of a level-1 grid: child (0,0,0) stands for 1 voxel, but at level 2 child
  // (1,1,1) of level 1 holds three finest voxels, so it is the heaviest.
  std::vector<FinestVoxel> voxels(4);
  voxels[0].cell = {0, 0, 0};
  voxels[0].uv = {0.1f, 0.1f};
  voxels[0].material = 1;
  for (int i = 1; i < 4; ++i) {
    voxels[i].cell = {2u + (i == 1), 2u + (i == 2), 2u + (i == 3)};
    voxels[i].uv = {0.9f, 0.9f};
    voxels[i].material = 7;
  }
  const SparseVoxelOctree svo = build_svo(voxels, 2);
  EXPECT_EQ(svo.levels[0].cells[0].uv, glm::vec2(0.9f, 0.9f));
  EXPECT_EQ(svo.levels[0].cells[0].material, 7);
  EXPECT_EQ(svo.levels[0].cells[0].weight, 4u);
}

TEST(SparseVoxelOctree, AThinSheetsParentShowsOneSideNotTheCancelledMean) {
  std::vector<FinestVoxel> voxels(3);
  voxels[0].cell = {0, 0, 0};
  voxels[0].normal = {0, 0, 1};
  voxels[1].cell = {1, 0, 0};
  voxels[1].normal = {0, 0, 1};
  voxels[2].cell = {0, 0, 1};
  voxels[2].normal = {0, 0, -1};
  voxels.push_back(voxels[2]);
  voxels[3].cell = {1, 0, 1};
  const SparseVoxelOctree svo = build_svo(voxels, 1);
  // Sum is zero: the heaviest child (ties: first in Morton order, cell (0,0,0)) gives +z.
  EXPECT_EQ(svo.levels[0].cells[0].normal(), glm::vec3(0, 0, 1));
}

TEST(SparseVoxelOctree, CellsOutsideTheGridOrGivenTwiceAreBadInput) {
  std::vector<FinestVoxel> voxels(2);
  voxels[1].cell = {4, 0, 0};
  EXPECT_THROW(build_svo(voxels, 2), Error);
  voxels[1].cell = {0, 0, 0};
  try {
    build_svo(voxels, 2);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("voxel (0, 0, 0) is given twice"), std::string::npos) << e.what();
  }
}

TEST(SparseVoxelOctree, MortonDecodeInvertsMortonCode) {
  std::mt19937 rng(9);
  for (int i = 0; i < 10000; ++i) {
    const glm::u32vec3 c(rng() % (1u << 21), rng() % (1u << 21), rng() % (1u << 21));
    EXPECT_EQ(morton_decode(morton_code(c.x, c.y, c.z)), c);
  }
}
