// The occupancy code against sets of cells built independently: random sets, full and single-cell sets,
// the odd widths of non-cubic pages, and damaged codes.
#include <gtest/gtest.h>

#include <random>
#include <set>

#include "vxp/formats/error.h"
#include "vxp/formats/occupancy_code.h"

using namespace vxp;

namespace {

std::vector<std::uint64_t> random_cells(unsigned bits, double density, std::uint32_t seed) {
  std::mt19937_64 rng(seed);
  std::set<std::uint64_t> cells;
  const std::uint64_t space = 1ull << bits;
  const auto wanted = static_cast<std::uint64_t>(double(space) * density);
  while (cells.size() < std::max<std::uint64_t>(wanted, 1)) cells.insert(rng() % space);
  return {cells.begin(), cells.end()};
}

void expect_bad_input(std::span<const std::uint8_t> code, unsigned bits, std::uint64_t expected,
                      const std::string& context) {
  try {
    decode_occupancy(code, bits, expected, "lookup_pages[5]: page (1, 2, 3)");
    ADD_FAILURE() << context << ": accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input) << context;
    EXPECT_NE(std::string(e.what()).find("lookup_pages[5]: page (1, 2, 3)"), std::string::npos) << e.what();
  }
}

}  // namespace

TEST(OccupancyCode, RandomSetsOfEveryWidthRoundTrip) {
  // 12 bits: a 16^3 page; 13 and 14: 32x16x16 and 32x32x16; 1 and 2: the top digit alone.
  for (unsigned bits : {1u, 2u, 3u, 4u, 5u, 9u, 12u, 13u, 14u, 15u})
    for (double density : {0.0, 0.01, 0.2, 0.7, 1.0}) {
      const auto cells = random_cells(bits, density, bits * 100 + static_cast<unsigned>(density * 10));
      const auto code = encode_occupancy(cells, bits);
      EXPECT_LE(code.size(), max_occupancy_code_bytes(1ull << bits));
      EXPECT_EQ(decode_occupancy(code, bits, cells.size(), "test"), cells) << bits << " bits, density " << density;
    }
}

TEST(OccupancyCode, ASingleCellGridNeedsNoBytes) {
  const std::vector<std::uint64_t> one = {0};
  EXPECT_TRUE(encode_occupancy(one, 0).empty());
  EXPECT_EQ(decode_occupancy({}, 0, 1, "test"), one);
  EXPECT_TRUE(encode_occupancy({}, 12).empty());
  EXPECT_TRUE(decode_occupancy({}, 12, 0, "test").empty());
}

TEST(OccupancyCode, TheCodeIsTheBreadthFirstChildMasks) {
  // Cells 0 and 9 of a 6-bit space: root mask has digits 0 and 1; their masks have digit 0 and digit 1.
  const std::vector<std::uint64_t> cells = {0, 9};
  EXPECT_EQ(encode_occupancy(cells, 6), (std::vector<std::uint8_t>{0b11, 0b01, 0b10}));
  // 4 bits: the top digit is 1 bit wide (2 children), then one 3-bit digit.
  const std::vector<std::uint64_t> high = {8 + 5};
  EXPECT_EQ(encode_occupancy(high, 4), (std::vector<std::uint8_t>{0b10, 1u << 5}));
}

TEST(OccupancyCode, EncoderRefusesUnsortedOrOutOfRangeCells) {
  const std::vector<std::uint64_t> unsorted = {3, 1}, repeated = {2, 2}, outside = {64};
  EXPECT_THROW(encode_occupancy(unsorted, 6), Error);
  EXPECT_THROW(encode_occupancy(repeated, 6), Error);
  EXPECT_THROW(encode_occupancy(outside, 6), Error);
}

TEST(OccupancyCode, DamagedCodesAreBadInputNamingTheItem) {
  const auto cells = random_cells(12, 0.1, 7);
  const auto code = encode_occupancy(cells, 12);
  expect_bad_input(code, 12, cells.size() + 1, "count above the code's");
  expect_bad_input(code, 12, cells.size() - 1, "count below the code's");
  expect_bad_input(std::span(code).first(code.size() - 1), 12, cells.size(), "truncated");
  auto longer = code;
  longer.push_back(1);
  expect_bad_input(longer, 12, cells.size(), "bytes left over");
  auto zero = code;
  zero[1] = 0;
  expect_bad_input(zero, 12, cells.size(), "a zero mask");
  // 13 bits: the top digit has 1 bit, so a root mask naming child 2 or above is out of range.
  const std::vector<std::uint8_t> wide_root = {0b100, 1, 1, 1, 1};
  expect_bad_input(wide_root, 13, 1, "root mask out of range");
  expect_bad_input({}, 12, 3, "no bytes for three cells");
  expect_bad_input(code, 0, 1, "bytes for a single-cell grid");
}
