// The lookup table on the GPU, read through lookup.glsl's lookup() (GpuLookupTable::read_cells), against the
// package's pages read on the CPU (formats/LookupPages::read_page: a table of ids per page, rebuilt independently).
#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <random>
#include <set>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/gpu_lookup_table.h"

using namespace vxp;

namespace {

using Cell = std::array<std::uint32_t, 3>;

// A torus at level 8 (radii 1 and 0.3): its levels 7 and 8 store hundreds of pages.
std::filesystem::path torus_package() { return test::converted_package("torus", test::torus(1.0, 0.3, 96, 32), 8); }

// The ids the package says `cells` hold (EMPTY where no page is stored), from LookupPages::read_page.
std::vector<std::uint32_t> package_ids(const LookupPages& pages, const std::vector<Cell>& cells) {
  const auto& h = pages.header();
  std::map<const PageEntry*, std::vector<std::uint32_t>> tables;  // each page read once
  std::vector<std::uint32_t> ids;
  for (const Cell& c : cells) {
    const PageEntry* entry = pages.find({c[0] / h.page_size[0], c[1] / h.page_size[1], c[2] / h.page_size[2]});
    if (!entry) {
      ids.push_back(kEmptyCell);
      continue;
    }
    auto it = tables.find(entry);
    if (it == tables.end()) it = tables.emplace(entry, pages.read_page(*entry)).first;
    ids.push_back(it->second[((c[2] % h.page_size[2]) * h.page_size[1] + c[1] % h.page_size[1]) * h.page_size[0] +
                             c[0] % h.page_size[0]]);
  }
  return ids;
}

// Every cell of page `e`.
std::vector<Cell> cells_of_page(const LookupPages& pages, std::size_t e) {
  const auto& h = pages.header();
  const auto& p = pages.entries()[e].page;
  std::vector<Cell> cells;
  for (std::uint32_t z = 0; z < h.page_size[2]; ++z)
    for (std::uint32_t y = 0; y < h.page_size[1]; ++y)
      for (std::uint32_t x = 0; x < h.page_size[0]; ++x)
        cells.push_back({p[0] * h.page_size[0] + x, p[1] * h.page_size[1] + y, p[2] * h.page_size[2] + z});
  return cells;
}

// Every page through `table`: a resident page reads back as the package says at all its occupied cells and two
// cells at random, a page not resident reads EMPTY there.
void expect_pages(const GpuLookupTable& table, const LookupPages& pages, std::mt19937& random) {
  const auto& h = pages.header();
  std::uniform_int_distribution<std::uint32_t> offset(0, h.page_size[0] * h.page_size[1] * h.page_size[2] - 1);
  std::vector<Cell> cells;
  std::vector<std::uint32_t> expected;
  for (std::uint32_t e = 0; e < pages.entries().size(); ++e) {
    const auto all = cells_of_page(pages, e);
    const auto ids = package_ids(pages, all);
    for (std::size_t c = 0; c < all.size(); ++c)
      if (ids[c] != kEmptyCell || c == offset(random) || c == offset(random)) {
        cells.push_back(all[c]);
        expected.push_back(table.page_resident(e) ? ids[c] : kEmptyCell);
      }
  }
  const auto got = table.read_cells(cells);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < cells.size(); ++i)
    if (got[i] != expected[i] && ++wrong <= 5)
      ADD_FAILURE() << "cell " << cells[i][0] << "," << cells[i][1] << "," << cells[i][2] << ": " << got[i] << " where "
                    << expected[i] << " was expected";
  EXPECT_EQ(wrong, 0u);
}

// The decoded pages of `entries`, in that order, as update_pages takes them.
std::vector<DecodedPage> pages_of(const DecodedLookup& decoded, const std::vector<std::uint32_t>& entries) {
  std::vector<DecodedPage> pages;
  for (std::uint32_t e : entries) pages.push_back(decoded.pages[e]);
  return pages;
}

// What the paged table should hold with `entries` resident.
std::uint64_t planned(const DecodedLookup& decoded, const std::vector<std::uint32_t>& entries) {
  std::uint64_t bytes = GpuLookupTable::base_gpu_bytes(decoded);
  for (std::uint32_t e : entries) bytes += GpuLookupTable::page_gpu_bytes(decoded, decoded.pages[e]);
  return bytes;
}

}  // namespace

// Every occupied cell of every page, and cells anywhere at random (EMPTY for pages not stored), read through the
// GPU's lookup() exactly as the package's own page tables say; the memory follows the voxels: the blocks resident
// are the non-empty 4^3 blocks of the level.
TEST(GpuLookupTable, PagedTableHoldsEveryStoredCellAndNothingElse) {
  const auto package = torus_package();
  GlContext context;
  const PackageReader reader(package);
  for (std::uint32_t level : {3u, 6u, 8u}) {
    const LookupPages pages(reader, level);
    const GpuLookupTable table(reader, level, LookupBackend::paged);
    EXPECT_EQ(table.backend(), LookupBackend::paged);
    EXPECT_EQ(table.pages_resident(), pages.entries().size());
    std::mt19937 random(level);
    expect_pages(table, pages, random);
    const auto& h = pages.header();
    std::uniform_int_distribution<std::uint32_t> coordinate(0, h.grid_cells - 1);
    std::vector<Cell> cells;
    for (int i = 0; i < 2000; ++i) cells.push_back({coordinate(random), coordinate(random), coordinate(random)});
    EXPECT_EQ(table.read_cells(cells), package_ids(pages, cells));
    // Outside the grid: empty.
    EXPECT_EQ(table.read_cell(h.grid_cells, 0, 0), kEmptyCell);
    // Blocks: the distinct 4^3 blocks of the level's cells.
    std::set<std::array<std::uint32_t, 3>> blocks;
    for (std::size_t e = 0; e < pages.entries().size(); ++e)
      for (const std::uint64_t code : pages.read_page_codes(pages.entries()[e])) {
        const auto p = pages.entries()[e].page;
        const glm::u32vec3 local = morton_decode(code);
        blocks.insert({(p[0] * h.page_size[0] + local.x) / 4, (p[1] * h.page_size[1] + local.y) / 4,
                       (p[2] * h.page_size[2] + local.z) / 4});
      }
    EXPECT_EQ(table.blocks_resident(), blocks.size()) << "level " << level;
  }
}

// A streamed table (LevelStreamer): pages uploaded and evicted in batches; after each batch the resident pages
// read back exactly wherever the pool has put them, the others read as empty, and the table holds the bytes
// planned for exactly those pages.
TEST(GpuLookupTable, StreamedPagesComeAndGoAndTheResidentOnesStayExact) {
  const auto package = torus_package();
  GlContext context;
  const PackageReader reader(package);
  const LookupPages pages(reader, 7);
  const DecodedLookup decoded = decode_lookup(reader, 7);
  const std::uint32_t count = static_cast<std::uint32_t>(decoded.entries.size());
  ASSERT_GT(count, 40u);
  const auto table = GpuLookupTable::without_pages(decoded, LookupBackend::paged);
  EXPECT_EQ(table->page_count(), count);
  EXPECT_EQ(table->pages_resident(), 0u);
  EXPECT_EQ(table->gpu_bytes(), planned(decoded, {}));
  std::mt19937 random(7);
  expect_pages(*table, pages, random);

  std::vector<std::uint32_t> odd, quarter, even;
  for (std::uint32_t e = 0; e < count; ++e) (e % 2 ? odd : even).push_back(e);
  for (std::uint32_t e = 1; e < count; e += 4) quarter.push_back(e);
  even.resize(even.size() / 2);

  table->update_pages({}, odd, pages_of(decoded, odd));
  EXPECT_EQ(table->pages_resident(), odd.size());
  EXPECT_EQ(table->gpu_bytes(), planned(decoded, odd));
  expect_pages(*table, pages, random);

  // Evict a quarter and upload half the even pages in one batch: the new pages take the freed slots.
  table->update_pages(quarter, even, pages_of(decoded, even));
  std::vector<std::uint32_t> resident;
  for (std::uint32_t e = 0; e < count; ++e)
    if ((e % 2 == 1 && e % 4 != 1) || (e % 2 == 0 && e / 2 < even.size())) resident.push_back(e);
  EXPECT_EQ(table->pages_resident(), resident.size());
  EXPECT_EQ(table->gpu_bytes(), planned(decoded, resident));
  for (std::uint32_t e = 0; e < count; ++e)
    EXPECT_EQ(table->page_resident(e), std::find(resident.begin(), resident.end(), e) != resident.end()) << e;
  expect_pages(*table, pages, random);

  // Pages already resident (upload) or not (evict) are skipped; a page past the directory or a count of decoded
  // pages that does not match are usage errors that change nothing.
  table->update_pages(quarter, odd, pages_of(decoded, odd));
  EXPECT_EQ(table->pages_resident(), resident.size() + quarter.size());
  EXPECT_THROW(table->update_pages({}, std::vector<std::uint32_t>{count}, pages_of(decoded, {0})), Error);
  EXPECT_THROW(table->update_pages({}, std::vector<std::uint32_t>{0}, {}), Error);
  EXPECT_EQ(table->pages_resident(), resident.size() + quarter.size());
  expect_pages(*table, pages, random);

  // Everything out, then everything in at once: the same bytes as a table uploaded whole.
  std::vector<std::uint32_t> all(count);
  for (std::uint32_t e = 0; e < count; ++e) all[e] = e;
  table->update_pages(all, {}, {});
  EXPECT_EQ(table->gpu_bytes(), planned(decoded, {}));
  expect_pages(*table, pages, random);
  table->update_pages({}, all, pages_of(decoded, all));
  EXPECT_EQ(table->gpu_bytes(), GpuLookupTable(decoded, LookupBackend::paged).gpu_bytes());
  EXPECT_EQ(table->gpu_bytes(), planned(decoded, all));
  expect_pages(*table, pages, random);
}

// decode_page from Morton codes: a block per distinct code / 64, in Morton order, its bits the codes % 64, its first
// point the page's first point plus the codes before it.
TEST(GpuLookupTable, DecodedPagesHoldTheirBlocksInMortonOrder) {
  PageDirectoryHeader header{};
  header.page_size[0] = header.page_size[1] = header.page_size[2] = 8;  // 8 blocks
  PageEntry entry{};
  entry.first_point = 100;
  const std::vector<std::uint64_t> codes = {0, 5, 63, 64 * 3 + 1, 64 * 7, 64 * 7 + 2};
  const DecodedPage page = decode_page(header, entry, codes);
  ASSERT_EQ(page.block_bits.size(), 1u);
  EXPECT_EQ(page.block_bits[0], (1u << 0) | (1u << 3) | (1u << 7));
  ASSERT_EQ(page.block_cells.size(), 3u);
  EXPECT_EQ(page.block_cells[0], (std::uint64_t(1) << 0) | (std::uint64_t(1) << 5) | (std::uint64_t(1) << 63));
  EXPECT_EQ(page.block_cells[1], std::uint64_t(1) << 1);
  EXPECT_EQ(page.block_cells[2], std::uint64_t(0b101));
  EXPECT_EQ(page.block_first, (std::vector<std::uint32_t>{100, 103, 104}));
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

// Where the driver has sparse textures (a GPU), the sparse back end reads every cell as the paged one does, and
// commits no more driver pages than the resident package pages lie in.
TEST(GpuLookupTable, SparseTableReadsAsThePagedOne) {
  const auto package = torus_package();
  GlContext context;
  if (!context.info().sparse_texture) GTEST_SKIP() << "this driver has no GL_ARB_sparse_texture";
  const PackageReader reader(package);
  const LookupPages pages(reader, 8);
  const GpuLookupTable sparse(reader, 8, LookupBackend::sparse);
  std::mt19937 random(8);
  expect_pages(sparse, pages, random);
  const DecodedLookup decoded = decode_lookup(reader, 8);
  const auto streamed = GpuLookupTable::without_pages(decoded, LookupBackend::sparse);
  std::vector<std::uint32_t> half;
  for (std::uint32_t e = 0; e < decoded.entries.size(); e += 2) half.push_back(e);
  streamed->update_pages({}, half, pages_of(decoded, half));
  expect_pages(*streamed, pages, random);
  EXPECT_LE(streamed->driver_pages_committed(), sparse.driver_pages_committed());
  streamed->update_pages(half, {}, {});
  EXPECT_EQ(streamed->driver_pages_committed(), 0u);
  expect_pages(*streamed, pages, random);
}

TEST(GpuLookupTable, BackendNamesParseAndBadOnesAreUsageErrors) {
  EXPECT_EQ(parse_lookup_backend("auto"), LookupBackend::automatic);
  EXPECT_EQ(parse_lookup_backend("sparse"), LookupBackend::sparse);
  EXPECT_EQ(parse_lookup_backend("paged"), LookupBackend::paged);
  EXPECT_THROW(parse_lookup_backend("dense"), Error);
}
