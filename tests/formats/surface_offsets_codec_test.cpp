// The surface_offsets section (SPEC.md, 2.1) and the coarse_occupancy codec: round trips, the stated range and step,
// and refusals of damaged bytes naming the section.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include "test_support.h"
#include "vxp/formats/coarse_occupancy.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/surface_offsets.h"

using namespace vxp;

namespace {

template <class F>
void expect_bad_input(F&& f, const std::string& where) {
  try {
    f();
    ADD_FAILURE() << "accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input) << e.what();
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(SurfaceOffsets, QuantizationCoversHalfTheCellDiagonalInStepsOfAHundredAndTwentySeventh) {
  EXPECT_NEAR(kSurfaceOffsetUnit * 127, std::sqrt(3.0) / 2, 1e-12);
  EXPECT_EQ(quantize_surface_offset(0), 0);
  EXPECT_EQ(quantize_surface_offset(std::sqrt(3.0) / 2), 127);
  EXPECT_EQ(quantize_surface_offset(-std::sqrt(3.0) / 2), -127);
  EXPECT_EQ(quantize_surface_offset(5.0), 127);  // clamped
  EXPECT_EQ(quantize_surface_offset(NAN), 0);
  for (double d = -0.866; d <= 0.866; d += 0.00123)
    EXPECT_LE(std::abs(surface_offset_cells(quantize_surface_offset(d)) - d), kSurfaceOffsetUnit / 2 + 1e-12) << d;
}

TEST(SurfaceOffsets, TheFootPointIsTheCellCentreMovedAlongTheDecodedNormal) {
  Point p;
  p.cell = {3, 4, 5};
  p.normal = glm::normalize(glm::vec3(1, 2, 2));
  const PointRecord r = encode_point(p);
  const glm::dvec3 n(decode_octahedral(r.normal));
  const glm::dvec3 foot = surface_point(r, 100);
  EXPECT_NEAR(glm::length(foot - glm::dvec3(3.5, 4.5, 5.5) - 100 * kSurfaceOffsetUnit * n), 0, 1e-12);
}

TEST(SurfaceOffsets, RoundTripAndRefusals) {
  std::vector<std::int8_t> offsets;
  for (int q = -127; q <= 127; ++q) offsets.push_back(static_cast<std::int8_t>(q));
  const auto raw = encode_surface_offsets(offsets, 9, 0x1234);
  EXPECT_EQ(raw.size(), 32 + offsets.size());
  EXPECT_EQ(decode_surface_offsets(raw, offsets.size(), 9, "p.vxp: surface_offsets[9]"), offsets);
  const std::string where = "p.vxp: surface_offsets[9]";
  expect_bad_input([&] { decode_surface_offsets(raw, offsets.size(), 8, where); }, where);          // level
  expect_bad_input([&] { decode_surface_offsets(raw, offsets.size() + 1, 9, where); }, where);      // count
  expect_bad_input([&] { decode_surface_offsets(std::span(raw).first(20), 0, 9, where); }, where);  // header
  auto damaged = raw;
  damaged[32 + 5] = std::byte(0x80);  // -128
  expect_bad_input([&] { decode_surface_offsets(damaged, offsets.size(), 9, where); }, where);
  damaged = raw;
  damaged[4] = std::byte(1);  // reserved
  expect_bad_input([&] { decode_surface_offsets(damaged, offsets.size(), 9, where); }, where);
  damaged = raw;
  damaged.pop_back();
  expect_bad_input([&] { decode_surface_offsets(damaged, offsets.size(), 9, where); }, where);
}

TEST(CoarseOccupancy, TheBlockIndexIsXFastestOverBlocksOfThePage) {
  const CoarseOccupancyLayout layout = CoarseOccupancyLayout::of({32, 32, 16}, 4);
  EXPECT_EQ(layout.blocks, (std::array<std::uint32_t, 3>{8, 8, 4}));
  EXPECT_EQ(layout.words_per_page, 4u);
  for (std::uint32_t z = 0; z < 16; ++z)
    for (std::uint32_t y = 0; y < 32; ++y)
      for (std::uint32_t x = 0; x < 32; ++x) ASSERT_EQ(layout.block_index(x, y, z), ((z / 4) * 8 + y / 4) * 8 + x / 4);
  // A block larger than the page: one block.
  const CoarseOccupancyLayout small = CoarseOccupancyLayout::of({2, 2, 2}, 4);
  EXPECT_EQ(small.block_count(), 1u);
  EXPECT_EQ(small.block_index(1, 1, 1), 0u);
  EXPECT_THROW(CoarseOccupancyLayout::of({16, 16, 16}, 3), Error);
}

TEST(CoarseOccupancy, RoundTripAndRefusals) {
  const std::array<std::uint32_t, 3> page = {16, 16, 16};
  const CoarseOccupancyLayout layout = CoarseOccupancyLayout::of(page, 4);
  std::vector<std::uint32_t> cells(16 * 16 * 16, kEmptyCell);
  cells[(3 * 16 + 9) * 16 + 14] = 7;  // cell (14, 9, 3): block (3, 2, 0) = 11
  const auto words = coarse_occupancy_of_cells(layout, page, cells);
  ASSERT_EQ(words.size(), 1u);
  EXPECT_EQ(words[0], 1ull << 11);
  std::vector<std::uint64_t> two = {words[0], 5};
  const auto raw = encode_coarse_occupancy(layout, two);
  const CoarseOccupancy back = decode_coarse_occupancy(raw, page, 2, "p.vxp: coarse_occupancy[4]");
  EXPECT_EQ(back.words, two);
  EXPECT_EQ(back.page(1)[0], 5u);
  const std::string where = "p.vxp: coarse_occupancy[4]";
  expect_bad_input([&] { decode_coarse_occupancy(raw, page, 3, where); }, where);
  expect_bad_input([&] { decode_coarse_occupancy(std::span(raw).first(raw.size() - 8), page, 2, where); }, where);
  auto damaged = raw;
  damaged[0] = std::byte(3);  // block size 3
  expect_bad_input([&] { decode_coarse_occupancy(damaged, page, 2, where); }, where);
}
