// The octree stages' sections: points reproduce the octree within the stated quantization, and the baked
// lookup table maps exactly the points (checked cell by cell, and by inspect's independent verifier).
#include <gtest/gtest.h>

#include <glm/geometric.hpp>
#include <set>

#include "sphere_voxels.h"
#include "tools/inspect/inspect.h"
#include "tools/svo/package_sections.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

using namespace vxp;

namespace {

SparseVoxelOctree sphere_octree(std::uint32_t level) { return build_svo(test::sphere_voxels(level), level); }

std::filesystem::path write_octree_package(const std::filesystem::path& path, const SparseVoxelOctree& svo,
                                           const LookupOptions& lookup) {
  PackageWriter writer(path);
  Metadata m;
  m.source_file = "analytic sphere";
  m.grid = {svo.finest_level, {0, 0, 0}, 1.0};
  write_metadata(writer, m);
  write_svo_nodes(writer, svo);
  write_lod_points(writer, svo);
  for (std::uint32_t level = 0; level <= svo.finest_level; ++level)
    write_lookup_level(writer, level, lod_point_records(svo.levels[level]), lookup);
  writer.commit();
  return path;
}

float srgb_to_linear(float s) { return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f); }

}  // namespace

TEST(LodPointsStage, DecodedPointsReproduceTheOctreeWithinQuantization) {
  const SparseVoxelOctree svo = sphere_octree(6);
  // Through the package: written at the default normal bits, read back and decoded.
  const auto path = write_octree_package(test::scratch_dir() / "s.vxp", svo, {});
  const PackageReader reader(path);
  for (std::uint32_t level = 0; level <= 6; ++level) {
    const auto records = read_lod_points(reader, level);
    ASSERT_EQ(records.size(), svo.voxel_count(level));
    for (std::size_t i = 0; i < records.size(); ++i) {
      const Point p = decode_point(records[i]);
      const SvoCell& cell = svo.levels[level].cells[i];
      EXPECT_EQ(glm::u32vec3(p.cell), morton_decode(svo.levels[level].codes[i]));
      // atan2(|a x b|, a . b) in double: acos near 1 would drown the error in rounding.
      const glm::dvec3 a(p.normal), b(cell.normal());
      const double angle = std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b)) * 180 / M_PI;
      EXPECT_LE(angle, normal_max_error_degrees(kDefaultNormalBits)) << "level " << level << " point " << i;
      EXPECT_NEAR(p.uv.x, cell.uv.x, 0.5 / 65535 + 1e-7);
      // sRGB8 rounding: within half a step in sRGB space.
      EXPECT_NEAR(std::pow(srgb_to_linear(p.srgba.g / 255.0f), 1 / 2.4), std::pow(cell.albedo().g, 1 / 2.4), 0.01);
      EXPECT_EQ(p.material, cell.material);
    }
  }
}

TEST(LinearToSrgb, MatchesTheStandardCurve) {
  EXPECT_EQ(linear_to_srgb8(0.0f), 0);
  EXPECT_EQ(linear_to_srgb8(1.0f), 255);
  EXPECT_EQ(linear_to_srgb8(0.5f), 188);  // 0.7354 * 255
  EXPECT_EQ(linear_to_srgb8(0.0031308f), 10);
  EXPECT_EQ(linear_to_srgb8(-1.0f), 0);
  EXPECT_EQ(linear_to_srgb8(7.0f), 255);
}

class BakeLookup : public ::testing::TestWithParam<std::array<std::uint32_t, 3>> {};

TEST_P(BakeLookup, EveryPointIsAtItsCellEveryNonEmptyCellIsAPointNoPageIsEmpty) {
  const SparseVoxelOctree svo = sphere_octree(7);
  const auto path = write_octree_package(test::scratch_dir() / "s.vxp", svo, {.page_size = GetParam()});
  const PackageReader reader(path);
  EXPECT_GT(verify_package(reader), 0u);  // inspect's own cross-reference check
  for (std::uint32_t level : {3u, 5u, 7u}) {
    const LookupPages lookup(reader, level);
    const auto& size = lookup.header().page_size;
    const auto records = lod_point_records(svo.levels[level]);
    std::set<std::uint64_t> seen;
    for (const auto& entry : lookup.entries()) {
      const auto cells = lookup.read_page(entry);
      std::uint32_t filled = 0;
      for (std::uint32_t z = 0; z < size[2]; ++z)
        for (std::uint32_t y = 0; y < size[1]; ++y)
          for (std::uint32_t x = 0; x < size[0]; ++x) {
            const std::uint32_t id = cells[(std::size_t(z) * size[1] + y) * size[0] + x];
            if (id == kEmptyCell) continue;
            ++filled;
            ASSERT_LT(id, records.size());
            // The page's points are one contiguous run of the level's points.
            EXPECT_GE(id, entry.first_point);
            EXPECT_LT(id, entry.first_point + entry.point_count);
            EXPECT_EQ(records[id].x, entry.page[0] * size[0] + x);
            EXPECT_EQ(records[id].y, entry.page[1] * size[1] + y);
            EXPECT_EQ(records[id].z, entry.page[2] * size[2] + z);
            seen.insert(id);
          }
      EXPECT_GT(filled, 0u) << "stored page is empty";
      EXPECT_EQ(filled, entry.point_count);
    }
    EXPECT_EQ(seen.size(), records.size()) << "level " << level;
  }
}

INSTANTIATE_TEST_SUITE_P(PageShapes, BakeLookup,
                         ::testing::Values(std::array<std::uint32_t, 3>{16, 16, 16},
                                           std::array<std::uint32_t, 3>{32, 32, 16},
                                           std::array<std::uint32_t, 3>{8, 8, 8}));

TEST(BakeLookup, CoarseOccupancyMarksExactlyTheNonEmptyBlocks) {
  const SparseVoxelOctree svo = sphere_octree(6);
  const auto path =
      write_octree_package(test::scratch_dir() / "s.vxp", svo, {.page_size = {16, 16, 16}, .block_size = 4});
  const PackageReader reader(path);
  const LookupPages lookup(reader, 6);
  const auto raw = reader.read(*reader.find(pkg::SectionKind::coarse_occupancy, 6));
  std::uint32_t head[2];
  std::memcpy(head, raw.data(), 8);
  ASSERT_EQ(head[0], 4u);
  ASSERT_EQ(head[1], 1u);  // 64 blocks of 4^3 in a 16^3 page: one word
  ASSERT_EQ(raw.size(), 16 + lookup.entries().size() * 8);
  for (std::size_t p = 0; p < lookup.entries().size(); ++p) {
    std::uint64_t word;
    std::memcpy(&word, raw.data() + 16 + p * 8, 8);
    const auto cells = lookup.read_page(lookup.entries()[p]);
    for (std::uint32_t b = 0; b < 64; ++b) {
      const std::uint32_t bx = b % 4, by = (b / 4) % 4, bz = b / 16;
      bool any = false;
      for (std::uint32_t z = 0; z < 4; ++z)
        for (std::uint32_t y = 0; y < 4; ++y)
          for (std::uint32_t x = 0; x < 4; ++x)
            any |= cells[((bz * 4 + z) * 16 + by * 4 + y) * 16 + bx * 4 + x] != kEmptyCell;
      EXPECT_EQ(bool(word >> b & 1), any) << "page " << p << " block " << b;
    }
  }
}

TEST(BakeLookup, PageShapesThatAreNotOneMortonRunAreRefused) {
  PackageWriter writer(test::scratch_dir() / "x.vxp");
  const std::vector<PointRecord> none;
  EXPECT_THROW(write_lookup_level(writer, 6, none, {.page_size = {16, 16, 32}}), Error);
  EXPECT_THROW(write_lookup_level(writer, 6, none, {.page_size = {64, 16, 16}}), Error);
  EXPECT_THROW(write_lookup_level(writer, 6, none, {.page_size = {12, 12, 12}}), Error);
}

TEST(SvoNodesSection, HoldsTheChildMasksOfEveryLevelAboveTheFinest) {
  const SparseVoxelOctree svo = sphere_octree(5);
  const auto path = write_octree_package(test::scratch_dir() / "s.vxp", svo, {});
  const PackageReader reader(path);
  EXPECT_EQ(reader.levels(pkg::SectionKind::svo_nodes), (std::vector<std::uint32_t>{0, 1, 2, 3, 4}));
  const auto raw = reader.read(*reader.find(pkg::SectionKind::svo_nodes, 3));
  ASSERT_EQ(raw.size(), svo.levels[3].child_masks.size());
  EXPECT_TRUE(std::memcmp(raw.data(), svo.levels[3].child_masks.data(), raw.size()) == 0);
}
