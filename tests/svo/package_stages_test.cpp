// The package stages over real files: convert in one write against the stages run one by one, reruns that
// replace only their own sections, and refusals.
#include <gtest/gtest.h>

#include "../voxelize/analytic_meshes.h"
#include "test_support.h"
#include "tools/inspect/inspect.h"
#include "tools/svo/package_stages.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/package_reader.h"

using namespace vxp;

namespace {

VoxelGridSet sphere_grids(std::uint32_t level) {
  VoxelizeOptions options;
  options.level = level;
  return voxelize(test::icosphere({0.1, -0.2, 0.3}, 1.0, 4), options, "icosphere");
}

std::vector<std::byte> stored_bytes(const PackageReader& reader, pkg::SectionKind kind, std::uint32_t level) {
  const SectionInfo* s = reader.find(kind, level);
  if (!s) return {};
  auto bytes = reader.stored(*s);
  return {bytes.begin(), bytes.end()};
}

}  // namespace

TEST(PackageStages, StagesRunOneByOneFromTheVdbFileGiveConvertsSections) {
  const auto dir = test::scratch_dir();
  const VoxelGridSet grids = sphere_grids(6);
  write_voxel_vdb(dir / "s.vdb", grids);
  write_converted_package(octree_of(grids), package_metadata(grids), {}, dir / "converted.vxp");

  const VoxelGridSet read = read_voxel_vdb(dir / "s.vdb");
  const SparseVoxelOctree svo = octree_of(read);
  EXPECT_EQ(svo.voxel_count(6), grids.surface->activeVoxelCount());
  run_build_svo(svo, package_metadata(read), dir / "staged.vxp");
  run_extract_lod_points(svo, package_metadata(read), pkg::Codec::zstd, dir / "staged.vxp");
  run_bake_lookup(dir / "staged.vxp", {});

  const PackageReader a(dir / "converted.vxp"), b(dir / "staged.vxp");
  EXPECT_GT(verify_package(a), 0u);
  EXPECT_GT(verify_package(b), 0u);
  for (std::uint32_t level = 0; level <= 6; ++level)
    for (auto kind : {pkg::SectionKind::svo_nodes, pkg::SectionKind::lod_points, pkg::SectionKind::page_directory,
                      pkg::SectionKind::lookup_pages, pkg::SectionKind::coarse_occupancy})
      EXPECT_EQ(stored_bytes(a, kind, level), stored_bytes(b, kind, level))
          << pkg::section_label(static_cast<std::uint32_t>(kind), level);
  const Metadata m = read_metadata(b);
  for (const char* stage : {"voxelize", "build-svo", "extract-lod-points", "bake-lookup"})
    EXPECT_TRUE(m.stages.contains(stage)) << stage;
}

TEST(PackageStages, ARerunReplacesOnlyItsOwnSections) {
  const auto dir = test::scratch_dir();
  const VoxelGridSet grids = sphere_grids(6);
  write_converted_package(octree_of(grids), package_metadata(grids), {}, dir / "p.vxp");
  std::vector<std::byte> points_before, lookup_before;
  {
    const PackageReader reader(dir / "p.vxp");
    points_before = stored_bytes(reader, pkg::SectionKind::lod_points, 6);
    lookup_before = stored_bytes(reader, pkg::SectionKind::lookup_pages, 6);
  }
  run_bake_lookup(dir / "p.vxp", {.page_size = {32, 32, 16}});
  const PackageReader reader(dir / "p.vxp");
  EXPECT_EQ(stored_bytes(reader, pkg::SectionKind::lod_points, 6), points_before);
  EXPECT_NE(stored_bytes(reader, pkg::SectionKind::lookup_pages, 6), lookup_before);
  EXPECT_EQ(LookupPages(reader, 6).header().page_size[2], 16u);
  EXPECT_EQ(LookupPages(reader, 6).header().page_size[0], 32u);
  EXPECT_GT(verify_package(reader), 0u);
  EXPECT_EQ(read_metadata(reader).stages["bake-lookup"]["parameters"]["page_size"], (nlohmann::json{32, 32, 16}));
}

TEST(PackageStages, AStageRefusesAPackageOfAnotherGrid) {
  const auto dir = test::scratch_dir();
  const VoxelGridSet six = sphere_grids(6), five = sphere_grids(5);
  run_build_svo(octree_of(six), package_metadata(six), dir / "p.vxp");
  try {
    run_extract_lod_points(octree_of(five), package_metadata(five), pkg::Codec::zstd, dir / "p.vxp");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input);
    EXPECT_NE(std::string(e.what()).find("another voxel grid"), std::string::npos) << e.what();
  }
  // The refused run left the package as it was.
  EXPECT_GT(verify_package(PackageReader(dir / "p.vxp")), 0u);
}

TEST(PackageStages, BakeLookupNeedsPoints) {
  const auto dir = test::scratch_dir();
  const VoxelGridSet grids = sphere_grids(4);
  run_build_svo(octree_of(grids), package_metadata(grids), dir / "p.vxp");
  EXPECT_THROW(run_bake_lookup(dir / "p.vxp", {}), Error);
}
