#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <map>

#include "test_support.h"
#include "vxp/formats/codec.h"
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

TEST(LookupPages, IdsRebuiltFromOccupancyEqualABruteForceTable) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  for (std::uint32_t page_size : {4u, 8u, 16u}) {
    test::write_sphere_package(path, {.finest_level = 6, .coarsest_level = 2, .page_size = page_size});
    const PackageReader reader(path);
    for (std::uint32_t level = 2; level <= 6; ++level) {
      // The table straight from the points: cell -> index in Morton order.
      std::map<std::array<std::uint32_t, 3>, std::uint32_t> table;
      const auto points = test::sphere_points(level);
      for (std::uint32_t id = 0; id < points.size(); ++id)
        table[{points[id].cell.x, points[id].cell.y, points[id].cell.z}] = id;
      const LookupPages lookup(reader, level);
      const auto ps = lookup.header().page_size;
      std::size_t seen = 0;
      for (const auto& e : lookup.entries()) {
        const auto cells = lookup.read_page(e);
        for (std::uint32_t z = 0; z < ps[2]; ++z)
          for (std::uint32_t y = 0; y < ps[1]; ++y)
            for (std::uint32_t x = 0; x < ps[0]; ++x) {
              const std::array<std::uint32_t, 3> cell = {e.page[0] * ps[0] + x, e.page[1] * ps[1] + y,
                                                         e.page[2] * ps[2] + z};
              const auto it = table.find(cell);
              const std::uint32_t id = cells[(std::size_t(z) * ps[1] + y) * ps[0] + x];
              ASSERT_EQ(id, it == table.end() ? kEmptyCell : it->second)
                  << "level " << level << " page size " << page_size << " cell " << cell[0] << "," << cell[1] << ","
                  << cell[2];
              seen += it != table.end();
            }
      }
      EXPECT_EQ(seen, points.size()) << "points outside every stored page";
    }
  }
}

TEST(LookupPages, ReadingOnePageTouchesOnlyThatPagesBytes) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  test::write_sphere_package(path);
  std::vector<PageEntry> entries;
  std::uint64_t pages_offset = 0;
  std::vector<std::uint32_t> page1_in_full_read;
  {
    const PackageReader reader(path);
    const LookupPages lookup(reader, 5);
    entries = lookup.entries();
    for (const auto& e : entries) {
      const auto cells = lookup.read_page(e);
      if (&e == &entries[1]) page1_in_full_read = cells;
    }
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
  EXPECT_EQ(lookup.read_page(lookup.entries()[1]), page1_in_full_read);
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

TEST(LookupPages, BuilderRefusesIdsThatAreNotThePagesMortonRun) {
  LookupPagesBuilder builder(4, {4, 4, 4});
  std::vector<std::uint32_t> cells(64, kEmptyCell);
  cells[0] = 10;  // cell (0,0,0), Morton 0
  cells[1] = 11;  // cell (1,0,0), Morton 1
  EXPECT_NO_THROW(builder.add_page({0, 0, 0}, cells, 10, 2));
  std::swap(cells[0], cells[1]);
  EXPECT_THROW(builder.add_page({1, 0, 0}, cells, 10, 2), Error);
  std::swap(cells[0], cells[1]);
  EXPECT_THROW(builder.add_page({2, 0, 0}, cells, 9, 2), Error);
  EXPECT_THROW(builder.add_page({3, 0, 0}, cells, 10, 3), Error);
  EXPECT_THROW(LookupPagesBuilder(4, {4, 8, 4}), Error) << "not one Morton run";
}

namespace {

// A package whose level-5 lookup holds the sphere's pages (codec none), with `damage` applied to the
// directory entries and page bytes before they are written.
std::filesystem::path damaged_lookup(
    const std::string& name, const std::function<void(std::vector<PageEntry>&, std::vector<std::byte>&)>& damage) {
  const auto dir = test::scratch_dir();
  test::write_sphere_package(dir / "good.vxp", {.finest_level = 5, .coarsest_level = 5, .codec = pkg::Codec::none});
  const PackageReader good(dir / "good.vxp");
  const auto directory = good.read(*good.find(pkg::SectionKind::page_directory, 5));
  const auto stored = good.stored(*good.find(pkg::SectionKind::lookup_pages, 5));
  PageDirectoryHeader header;
  std::memcpy(&header, directory.data(), sizeof header);
  std::vector<PageEntry> entries(header.page_count);
  std::memcpy(entries.data(), directory.data() + sizeof header, entries.size() * sizeof(PageEntry));
  std::vector<std::byte> pages(stored.begin(), stored.end());
  damage(entries, pages);
  std::vector<std::byte> raw(sizeof header + entries.size() * sizeof(PageEntry));
  std::memcpy(raw.data(), &header, sizeof header);
  std::memcpy(raw.data() + sizeof header, entries.data(), entries.size() * sizeof(PageEntry));
  const auto path = dir / name;
  PackageWriter writer(path);
  writer.add(pkg::SectionKind::page_directory, 5, raw, {.item_count = entries.size()});
  writer.add_encoded({pkg::SectionKind::lookup_pages, 5, 0, 0, pages.size(), pkg::Codec::none, pkg::kSectionRequired, 0,
                      entries.size(), true},
                     pages);
  writer.commit();
  return path;
}

void expect_page_bad_input(const std::filesystem::path& path, std::size_t page, const std::string& words) {
  const PackageReader reader(path);
  const LookupPages lookup(reader, 5);
  const auto& e = lookup.entries()[page];
  const std::string name =
      "page (" + std::to_string(e.page[0]) + ", " + std::to_string(e.page[1]) + ", " + std::to_string(e.page[2]) + ")";
  try {
    lookup.read_page(e);
    ADD_FAILURE() << words << ": accepted";
  } catch (const Error& err) {
    const std::string message = err.what();
    EXPECT_EQ(err.kind(), ErrorKind::bad_input);
    EXPECT_NE(message.find("lookup_pages[5]"), std::string::npos) << message;
    EXPECT_NE(message.find(name), std::string::npos) << message;
    EXPECT_NE(message.find(words), std::string::npos) << message;
  }
}

}  // namespace

TEST(LookupPages, APageHoldingOtherThanTheDirectorysCountIsBadInput) {
  const auto path = damaged_lookup(
      "count.vxp", [](std::vector<PageEntry>& entries, std::vector<std::byte>&) { entries[2].point_count += 1; });
  expect_page_bad_input(path, 2, "expected");
}

TEST(LookupPages, ATruncatedPageIsBadInput) {
  const auto path = damaged_lookup("cut.vxp", [](std::vector<PageEntry>& entries, std::vector<std::byte>& pages) {
    PageEntry& e = entries[1];
    ASSERT_EQ(e.codec, static_cast<std::uint32_t>(pkg::Codec::none));
    e.stored_size -= 1;
    e.raw_size -= 1;
    e.checksum = checksum(std::span(pages).subspan(e.offset, e.stored_size));
  });
  expect_page_bad_input(path, 1, "ends early");
}

TEST(LookupPages, ADirectoryWithIdsPastThirtyTwoBitsIsBadInput) {
  const auto path = damaged_lookup("ids.vxp", [](std::vector<PageEntry>& entries, std::vector<std::byte>&) {
    entries[0].first_point = kEmptyCell - 1;
  });
  const PackageReader reader(path);
  try {
    LookupPages lookup(reader, 5);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("page_directory[5]"), std::string::npos) << e.what();
  }
}

// SPEC.md: a reader refuses non-zero reserved fields (a later version may give them a meaning).
TEST(LookupPages, ADirectoryEntryWithReservedFieldsSetIsBadInputNamingTheEntry) {
  for (int field = 0; field < 2; ++field) {
    const auto path = damaged_lookup("reserved.vxp", [&](std::vector<PageEntry>& entries, std::vector<std::byte>&) {
      if (field == 0)
        entries[3].reserved0 = 1;
      else
        entries[3].reserved1 = std::uint64_t(1) << 40;
    });
    const PackageReader reader(path);
    try {
      LookupPages lookup(reader, 5);
      ADD_FAILURE() << "field " << field << " accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_input);
      EXPECT_NE(std::string(e.what()).find("entry 3"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("reserved"), std::string::npos) << e.what();
    }
  }
}
