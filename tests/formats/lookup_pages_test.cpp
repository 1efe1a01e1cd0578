#include <gtest/gtest.h>

#include <cstring>
#include <map>

#include "test_support.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

using namespace vxp;

TEST(LookupPages, EveryPointIsFoundAtItsCellAndEveryStoredPageHoldsPoints) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  test::write_sphere_package(path);
  const PackageReader reader(path);
  for (std::uint32_t level = 3; level <= 5; ++level) {
    const auto points = test::sphere_points(level);
    const LookupPages lookup(reader, level);
    const auto ps = lookup.header().page_size[0];
    std::map<const PageEntry*, std::vector<std::uint32_t>> cache;
    for (std::uint32_t id = 0; id < points.size(); ++id) {
      const auto c = points[id].cell;
      const PageEntry* e = lookup.find({c.x / ps, c.y / ps, c.z / ps});
      ASSERT_NE(e, nullptr) << "no page for point " << id;
      auto& cells = cache[e];
      if (cells.empty()) cells = lookup.read_page(*e);
      EXPECT_EQ(cells[(std::size_t(c.z % ps) * ps + c.y % ps) * ps + c.x % ps], id);
    }
    std::uint64_t filled = 0;
    for (const auto& e : lookup.entries()) {
      const auto cells = lookup.read_page(e);
      const auto n = std::count_if(cells.begin(), cells.end(), [](auto c) { return c != kEmptyCell; });
      EXPECT_GT(n, 0) << "a stored page is empty";
      EXPECT_EQ(std::uint32_t(n), e.point_count);
      filled += n;
    }
    EXPECT_EQ(filled, points.size()) << "non-empty cells that map to no point, or points without a cell";
  }
}

TEST(LookupPages, EmptyRegionsHaveNoPage) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  test::write_sphere_package(path, {.finest_level = 6, .coarsest_level = 6, .page_size = 4});
  const PackageReader reader(path);
  const LookupPages lookup(reader, 6);
  // The sphere's centre (r = 0.8 of 1) is empty: the page holding cell (32, 32, 32) is not stored.
  EXPECT_EQ(lookup.find({8, 8, 8}), nullptr);
  EXPECT_LT(lookup.entries().size(), 16u * 16 * 16);
}

TEST(LookupPages, ReadingOnePageTouchesOnlyThatPagesBytes) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  test::write_sphere_package(path);
  std::vector<PageEntry> entries;
  std::uint64_t pages_offset = 0;
  {
    const PackageReader reader(path);
    entries = LookupPages(reader, 5).entries();
    pages_offset = reader.find(pkg::SectionKind::lookup_pages, 5)->offset;
  }
  ASSERT_GE(entries.size(), 3u);
  // Zero every page's bytes except page 1's: page 1 must still read, the others must fail.
  auto bytes = test::read_file(path);
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (i != 1) std::memset(bytes.data() + pages_offset + entries[i].offset, 0, entries[i].stored_size);
  test::write_file(path, bytes);
  const PackageReader reader(path);
  const LookupPages lookup(reader, 5);
  EXPECT_NO_THROW(lookup.read_page(lookup.entries()[1]));
  EXPECT_THROW(lookup.read_page(lookup.entries()[0]), Error);
  EXPECT_THROW(lookup.read_page(lookup.entries()[2]), Error);
}

TEST(LookupPages, TheGpuPageShape32x32x16IsSupported) {
  const auto path = test::scratch_dir() / "shape.vxp";
  {
    PackageWriter writer(path);
    LookupPagesBuilder builder(6, {32, 32, 16});
    std::vector<std::uint32_t> cells(32 * 32 * 16, kEmptyCell);
    cells[5] = 0;
    builder.add_page({1, 0, 3}, cells, 0, 1);
    builder.write(writer);
    writer.commit();
  }
  const PackageReader reader(path);
  const LookupPages lookup(reader, 6);
  EXPECT_EQ(lookup.header().page_size[2], 16u);
  ASSERT_NE(lookup.find({1, 0, 3}), nullptr);
  EXPECT_EQ(lookup.read_page(*lookup.find({1, 0, 3}))[5], 0u);
}

TEST(LookupPages, BuilderRefusesEmptyPagesAndBadShapes) {
  LookupPagesBuilder builder(4, {4, 4, 4});
  std::vector<std::uint32_t> empty(64, kEmptyCell);
  EXPECT_THROW(builder.add_page({0, 0, 0}, empty, 0, 0), Error);
  EXPECT_THROW(builder.add_page({0, 0, 0}, std::vector<std::uint32_t>(10, 0), 0, 1), Error);
  EXPECT_THROW(LookupPagesBuilder(4, {0, 4, 4}), Error);
  EXPECT_THROW(LookupPagesBuilder(4, {3, 4, 4}), Error);
}
