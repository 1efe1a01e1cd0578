// The lookup table on the GPU against the package's pages read on the CPU (formats/LookupPages).
#include <gtest/gtest.h>

#include <random>

#include "render_support.h"
#include "tests/voxelize/analytic_meshes.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/package_reader.h"
#include "vxp/runtime/gl_context.h"
#include "vxp/runtime/gpu_lookup_table.h"

using namespace vxp;

TEST(GpuLookupTable, PagedTableHoldsEveryStoredCellAndNothingElse) {
  const auto package = test::converted_package("torus", test::torus(1.0, 0.3, 96, 32), 8);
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

TEST(GpuLookupTable, SparseWithoutTheExtensionIsAnEnvironmentError) {
  const auto package = test::converted_package("torus", test::torus(1.0, 0.3, 96, 32), 8);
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
