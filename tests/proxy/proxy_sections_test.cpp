// The proxies in the package: convert and simplify-proxy write a level_proxy_mesh per level and the whole object's
// proxy_mesh;
// which proxy serves a level (read_proxy_for_level, SPEC.md "proxy_mesh"), for a package of this version and a
// 2.0 package that holds the whole object's alone.
#include <gtest/gtest.h>

#include "../voxelize/analytic_meshes.h"
#include "proxy_test_support.h"
#include "test_support.h"
#include "tools/proxy/proxy_stage.h"
#include "tools/svo/package_stages.h"
#include "vxp/formats/error.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"
#include "vxp/formats/proxy_mesh.h"

using namespace vxp;

namespace {

std::filesystem::path converted_sphere(std::uint32_t level) {
  VoxelizeOptions options;
  options.level = level;
  const VoxelGridSet grids = voxelize(test::icosphere({0.1, -0.2, 0.3}, 1.0, 4), options, "icosphere");
  const auto path = test::scratch_dir() / "sphere.vxp";
  write_converted_package(octree_of(grids), package_metadata(grids), {}, path);
  return path;
}

std::vector<std::byte> stored_bytes(const PackageReader& reader, const SectionInfo& s) {
  const auto bytes = reader.stored(s);
  return {bytes.begin(), bytes.end()};
}

}  // namespace

TEST(ProxySections, ConvertWritesAProxyForEveryLevelThatServesIt) {
  const auto path = converted_sphere(7);
  const PackageReader reader(path);
  for (std::uint32_t level = 0; level <= 7; ++level) {
    const SectionInfo* own = reader.find(pkg::SectionKind::level_proxy_mesh, level);
    EXPECT_EQ(own->flags & pkg::kSectionRequired, 0u);  // a 2.0 reader skips it
    ASSERT_NE(own, nullptr) << level;
    EXPECT_EQ(proxy_section_for_level(reader, level), own);
    const ProxyMesh mesh = read_proxy_for_level(reader, level);
    EXPECT_EQ(mesh.triangles.size(), own->item_count);
    EXPECT_EQ(test::corners_outside(mesh, read_level_cells(reader, level), level, 300), 0u) << level;
  }
  // The whole object's proxy is the meshed level's (proxy_level 6), for readers that know only it.
  const SectionInfo* whole = reader.find(pkg::SectionKind::proxy_mesh);
  ASSERT_NE(whole, nullptr);
  EXPECT_EQ(stored_bytes(reader, *whole), stored_bytes(reader, *reader.find(pkg::SectionKind::level_proxy_mesh, 6)));
  // The record says what each level is and that it was checked.
  const auto record = read_metadata(reader).stages["simplify-proxy"];
  ASSERT_EQ(record["result"]["levels"].size(), 8u);
  for (const auto& l : record["result"]["levels"]) {
    EXPECT_EQ(l["enclosure"]["cells_outside"], 0);
    EXPECT_EQ(l["enclosure"]["triangles_touching"], 0);
    EXPECT_EQ(l["method"], l["level"].get<int>() <= 6 ? "meshed" : "tightened");
  }
}

TEST(ProxySections, SimplifyProxyReplacesOnlyTheProxiesAndReportsEachLevel) {
  const auto path = converted_sphere(7);
  std::map<std::string, std::vector<std::byte>> before;
  {
    const PackageReader reader(path);
    for (const auto& s : reader.sections())
      if (s.kind != pkg::SectionKind::metadata && s.kind != pkg::SectionKind::proxy_mesh &&
          s.kind != pkg::SectionKind::level_proxy_mesh)
        before[s.label()] = stored_bytes(reader, s);
  }
  ProxyOptions options;
  options.measure_gap = true;
  options.target_triangles = 500;
  const auto result = run_simplify_proxy(path, options);
  EXPECT_EQ(result["stage"], "simplify-proxy");
  EXPECT_EQ(result["sections"].size(), 9u);  // level_proxy_mesh[0..7] and proxy_mesh
  ASSERT_EQ(result["levels"].size(), 8u);
  EXPECT_LE(result["levels"][6]["triangles"].get<int>(), 500);
  EXPECT_TRUE(result["levels"][7].contains("gap"));
  EXPECT_GT(result["levels"][7]["gap"]["rays_hitting"].get<int>(), 0);
  const PackageReader reader(path);
  const std::vector<SectionInfo> sections = reader.sections();
  for (const auto& entry : before) {
    const std::string& label = entry.first;  // not a structured binding: C++17 lambdas cannot capture one
    const auto it =
        std::find_if(sections.begin(), sections.end(), [&](const SectionInfo& s) { return s.label() == label; });
    ASSERT_NE(it, sections.end()) << label;
    EXPECT_EQ(stored_bytes(reader, *it), entry.second) << label;
  }
  EXPECT_EQ(read_metadata(reader).stages["simplify-proxy"]["parameters"]["target_triangles"], 500);
}

// A 2.0 package holds one proxy for the whole object: it serves every level.
TEST(ProxySections, TheWholeObjectProxyOfA20PackageServesEveryLevel) {
  const auto path = test::scratch_dir() / "old.vxp";
  test::write_sphere_package(path);
  const PackageReader reader(path);
  const SectionInfo* whole = reader.find(pkg::SectionKind::proxy_mesh);
  ASSERT_NE(whole, nullptr);
  for (std::uint32_t level = 0; level <= 16; ++level) EXPECT_EQ(proxy_section_for_level(reader, level), whole);
  EXPECT_EQ(read_proxy_for_level(reader, 9).triangles.size(), 12u);
}

// A level without a proxy of its own takes the nearest coarser level's, which encloses its cells too; below the
// coarsest, the whole object's; with none of these, nothing serves it.
TEST(ProxySections, ALevelWithoutItsOwnProxyUsesTheNearestCoarserOne) {
  const auto path = test::scratch_dir() / "some.vxp";
  const auto cube = encode_proxy_mesh(test::box_in_cells(1, 0, 2));
  {
    PackageWriter writer(path);
    write_metadata(writer, Metadata{});
    writer.add(pkg::SectionKind::level_proxy_mesh, 3, cube, {.item_count = 12});
    writer.add(pkg::SectionKind::level_proxy_mesh, 5, cube, {.item_count = 12});
    writer.commit();
  }
  {
    const PackageReader reader(path);
    EXPECT_EQ(proxy_section_for_level(reader, 2), nullptr);
    EXPECT_THROW(read_proxy_for_level(reader, 2), Error);
    EXPECT_EQ(proxy_section_for_level(reader, 3)->level, 3u);
    EXPECT_EQ(proxy_section_for_level(reader, 4)->level, 3u);
    EXPECT_EQ(proxy_section_for_level(reader, 11)->level, 5u);
  }
  {
    PackageWriter writer(path);
    writer.copy_from(PackageReader(path), [](const SectionInfo&) { return true; });
    writer.add(pkg::SectionKind::proxy_mesh, pkg::kNoLevel, cube, {.item_count = 12});
    writer.commit();
  }
  const PackageReader reader(path);
  EXPECT_EQ(proxy_section_for_level(reader, 2)->level, pkg::kNoLevel);
  EXPECT_EQ(proxy_section_for_level(reader, 4)->level, 3u);
}

TEST(ProxySections, AProxyWhoseTriangleCountDisagreesWithTheTocIsBadInput) {
  const auto path = test::scratch_dir() / "wrong.vxp";
  {
    PackageWriter writer(path);
    write_metadata(writer, Metadata{});
    writer.add(pkg::SectionKind::level_proxy_mesh, 4, encode_proxy_mesh(test::box_in_cells(1, 0, 2)),
               {.item_count = 11});
    writer.commit();
  }
  EXPECT_THROW(read_proxy_for_level(PackageReader(path), 4), Error);
}
