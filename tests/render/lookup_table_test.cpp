// The lookup table on the GPU against the package's pages read on the CPU (formats/LookupPages).
#include <gtest/gtest.h>

#include <algorithm>
#include <random>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/gpu_lookup_table.h"

using namespace vxp;

namespace {

// A torus at level 8 (radii 1 and 0.3): its levels 7 and 8 store hundreds of pages.
std::filesystem::path torus_package() { return test::converted_package("torus", test::torus(1.0, 0.3, 96, 32), 8); }

std::size_t cells_per_page(const DecodedLookup& decoded) {
  const auto& size = decoded.header.page_size;
  return std::size_t(size[0]) * size[1] * size[2];
}

// The cells of `entries`, in that order, as update_pages takes them.
std::vector<std::uint32_t> cells_of(const DecodedLookup& decoded, const std::vector<std::uint32_t>& entries) {
  const std::size_t n = cells_per_page(decoded);
  std::vector<std::uint32_t> cells;
  for (std::uint32_t e : entries)
    cells.insert(cells.end(), decoded.cells.begin() + e * n, decoded.cells.begin() + (e + 1) * n);
  return cells;
}

// Every page of `decoded` through `table`: a resident page reads back its first occupied cell and one cell
// picked at random exactly, a page not resident reads EMPTY there.
void expect_pages(const GpuLookupTable& table, const DecodedLookup& decoded, std::mt19937& random) {
  const auto& h = decoded.header;
  const std::size_t n = cells_per_page(decoded);
  std::uniform_int_distribution<std::size_t> any_cell(0, n - 1);
  for (std::uint32_t e = 0; e < decoded.entries.size(); ++e) {
    const std::uint32_t* cells = decoded.cells.data() + e * n;
    const std::size_t first = std::find_if(cells, cells + n, [](auto c) { return c != kEmptyCell; }) - cells;
    for (std::size_t c : {first, any_cell(random)}) {
      const std::uint32_t x = c % h.page_size[0], y = (c / h.page_size[0]) % h.page_size[1],
                          z = c / (std::size_t(h.page_size[0]) * h.page_size[1]);
      const auto& p = decoded.entries[e].page;
      ASSERT_EQ(table.read_cell(p[0] * h.page_size[0] + x, p[1] * h.page_size[1] + y, p[2] * h.page_size[2] + z),
                table.page_resident(e) ? cells[c] : kEmptyCell)
          << "page " << e << (table.page_resident(e) ? " (resident)" : " (not resident)") << ", cell " << c;
    }
  }
}

}  // namespace

TEST(GpuLookupTable, PagedTableHoldsEveryStoredCellAndNothingElse) {
  const auto package = torus_package();
  GlContext context;
  const PackageReader reader(package);
  for (std::uint32_t level : {3u, 6u}) {
    const LookupPages pages(reader, level);
    const GpuLookupTable table(reader, level, LookupBackend::paged);
    EXPECT_EQ(table.backend(), LookupBackend::paged);
    EXPECT_EQ(table.pages_resident(), pages.entries().size());
    const auto& h = pages.header();
    // Every cell of two stored pages, exactly.
    for (std::size_t e : {std::size_t(0), pages.entries().size() - 1}) {
      const auto& entry = pages.entries()[e];
      const auto cells = pages.read_page(entry);
      for (std::uint32_t z = 0; z < h.page_size[2]; ++z)
        for (std::uint32_t y = 0; y < h.page_size[1]; ++y)
          for (std::uint32_t x = 0; x < h.page_size[0]; ++x)
            ASSERT_EQ(table.read_cell(entry.page[0] * h.page_size[0] + x, entry.page[1] * h.page_size[1] + y,
                                      entry.page[2] * h.page_size[2] + z),
                      cells[(std::size_t(z) * h.page_size[1] + y) * h.page_size[0] + x]);
    }
    // Random cells anywhere: the GPU says what the CPU pages say (EMPTY for pages not stored).
    std::mt19937 random(level);
    std::uniform_int_distribution<std::uint32_t> coordinate(0, h.grid_cells - 1);
    for (int i = 0; i < 300; ++i) {
      const std::uint32_t c[3] = {coordinate(random), coordinate(random), coordinate(random)};
      const PageEntry* entry = pages.find({c[0] / h.page_size[0], c[1] / h.page_size[1], c[2] / h.page_size[2]});
      std::uint32_t expected = kEmptyCell;
      if (entry) {
        const auto cells = pages.read_page(*entry);
        expected = cells[((c[2] % h.page_size[2]) * h.page_size[1] + c[1] % h.page_size[1]) * h.page_size[0] +
                         c[0] % h.page_size[0]];
      }
      ASSERT_EQ(table.read_cell(c[0], c[1], c[2]), expected);
    }
  }
}

// A streamed table (LevelStreamer): pages uploaded and evicted in batches; after each batch the resident pages
// read back exactly wherever the pool has moved them, the others read as empty, and the table holds the bytes
// planned for that many pages.
TEST(GpuLookupTable, StreamedPagesComeAndGoAndTheResidentOnesStayExact) {
  const auto package = torus_package();
  GlContext context;
  const PackageReader reader(package);
  const DecodedLookup decoded = decode_lookup(reader, 7);
  const std::uint32_t count = static_cast<std::uint32_t>(decoded.entries.size());
  ASSERT_GT(count, 40u);
  const auto table = GpuLookupTable::without_pages(decoded, LookupBackend::paged);
  EXPECT_EQ(table->page_count(), count);
  EXPECT_EQ(table->pages_resident(), 0u);
  EXPECT_EQ(table->gpu_bytes(), GpuLookupTable::planned_gpu_bytes(decoded, 0));
  std::mt19937 random(7);
  expect_pages(*table, decoded, random);

  std::vector<std::uint32_t> odd, quarter, even;
  for (std::uint32_t e = 0; e < count; ++e) (e % 2 ? odd : even).push_back(e);
  for (std::uint32_t e = 1; e < count; e += 4) quarter.push_back(e);
  even.resize(even.size() / 2);

  table->update_pages({}, odd, cells_of(decoded, odd));
  EXPECT_EQ(table->pages_resident(), odd.size());
  EXPECT_EQ(table->gpu_bytes(), GpuLookupTable::planned_gpu_bytes(decoded, odd.size()));
  expect_pages(*table, decoded, random);

  // Evict a quarter and upload half the even pages in one batch: the pool repacks around the holes.
  table->update_pages(quarter, even, cells_of(decoded, even));
  const std::uint64_t resident = odd.size() - quarter.size() + even.size();
  EXPECT_EQ(table->pages_resident(), resident);
  EXPECT_EQ(table->gpu_bytes(), GpuLookupTable::planned_gpu_bytes(decoded, resident));
  for (std::uint32_t e = 0; e < count; ++e)
    EXPECT_EQ(table->page_resident(e), (e % 2 == 1 && e % 4 != 1) || (e % 2 == 0 && e / 2 < even.size())) << e;
  expect_pages(*table, decoded, random);

  // Pages already resident (upload) or not (evict) are skipped; a page past the directory or cells of the wrong
  // size are usage errors that change nothing.
  table->update_pages(quarter, odd, cells_of(decoded, odd));
  EXPECT_EQ(table->pages_resident(), resident + quarter.size());
  EXPECT_THROW(table->update_pages({}, std::vector<std::uint32_t>{count}, cells_of(decoded, {0})), Error);
  EXPECT_THROW(table->update_pages({}, std::vector<std::uint32_t>{0}, {}), Error);
  EXPECT_EQ(table->pages_resident(), resident + quarter.size());
  expect_pages(*table, decoded, random);

  // A whole level uploaded at once holds what the planner says.
  EXPECT_EQ(GpuLookupTable(decoded, LookupBackend::paged).gpu_bytes(), GpuLookupTable::planned_gpu_bytes(decoded));
}

// The three ways a batch can leave the pool of a level with hundreds of pages: the same box (no copy), more
// rows of the same width (one block copy, slots kept) and a box of another shape (each page moved).
TEST(GpuLookupTable, StreamedPagesStayExactWhetherThePoolKeepsGrowsOrReshapesItsBox) {
  const auto package = torus_package();
  GlContext context;
  const PackageReader reader(package);
  const DecodedLookup decoded = decode_lookup(reader, 8);
  const std::uint32_t count = static_cast<std::uint32_t>(decoded.entries.size());
  ASSERT_GT(count, 340u) << "enough pages for rows of 128 bricks";
  const auto table = GpuLookupTable::without_pages(decoded, LookupBackend::paged);
  std::mt19937 random(8);
  std::vector<std::uint32_t> order(count);
  for (std::uint32_t e = 0; e < count; ++e) order[e] = e;
  std::shuffle(order.begin(), order.end(), random);
  auto batch = [&](std::size_t from, std::size_t to) {
    std::vector<std::uint32_t> entries(order.begin() + from, order.begin() + to);
    return std::make_pair(entries, cells_of(decoded, entries));
  };
  std::size_t resident = 0;
  // 200 pages (a box of 128 x 2), 20 more (the same box), 100 more (128 x 3: rows added), then 10 out (the
  // same box) and all but 20 out (a box 20 wide).
  for (const auto& [from, to] : {std::pair<std::size_t, std::size_t>{0, 200}, {200, 220}, {220, 320}}) {
    const auto [entries, cells] = batch(from, to);
    table->update_pages({}, entries, cells);
    resident += entries.size();
    ASSERT_EQ(table->pages_resident(), resident);
    EXPECT_EQ(table->gpu_bytes(), GpuLookupTable::planned_gpu_bytes(decoded, resident));
    expect_pages(*table, decoded, random);
  }
  for (std::size_t keep : {std::size_t(310), std::size_t(20)}) {
    const auto [entries, cells] = batch(keep, resident);
    table->update_pages(entries, {}, {});
    resident = keep;
    ASSERT_EQ(table->pages_resident(), resident);
    EXPECT_EQ(table->gpu_bytes(), GpuLookupTable::planned_gpu_bytes(decoded, resident));
    expect_pages(*table, decoded, random);
  }
}

TEST(GpuLookupTable, SparseWithoutTheExtensionIsAnEnvironmentError) {
  const auto package = torus_package();
  GlContext context;
  if (context.info().sparse_texture) GTEST_SKIP() << "this driver has GL_ARB_sparse_texture";
  const PackageReader reader(package);
  try {
    GpuLookupTable table(reader, 6, LookupBackend::sparse);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::environment);
    EXPECT_NE(std::string(e.what()).find("GL_ARB_sparse_texture"), std::string::npos) << e.what();
  }
  EXPECT_EQ(GpuLookupTable(reader, 6, LookupBackend::automatic).backend(), LookupBackend::paged);
}

TEST(GpuLookupTable, BackendNamesParseAndBadOnesAreUsageErrors) {
  EXPECT_EQ(parse_lookup_backend("auto"), LookupBackend::automatic);
  EXPECT_EQ(parse_lookup_backend("sparse"), LookupBackend::sparse);
  EXPECT_EQ(parse_lookup_backend("paged"), LookupBackend::paged);
  EXPECT_THROW(parse_lookup_backend("dense"), Error);
}
