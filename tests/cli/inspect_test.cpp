// inspect's verification and extraction, called as library functions.
#include <gtest/gtest.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <fstream>

#include "test_support.h"
#include "tools/inspect/inspect.h"
#include "vxp/formats/error.h"
#include "vxp/formats/lod_points_codec.h"
#include "vxp/formats/lookup_pages.h"
#include "vxp/formats/materials.h"
#include "vxp/formats/metadata.h"
#include "vxp/formats/package_reader.h"
#include "vxp/formats/package_writer.h"

using namespace vxp;
using Mesh = OpenMesh::TriMesh_ArrayKernelT<>;

namespace {

// A package whose only flaw is its lookup page: two points at x = 0 and 1, and a page whose occupied
// cells are x = 0 and `second_x`, naming points first_point and first_point + 1 (a page stores only its
// occupancy, so a wrong first_point or a wrong cell is how a lookup names the wrong point).
void write_package_with_bad_lookup(const std::filesystem::path& path, std::uint32_t first_point,
                                   std::uint32_t second_x) {
  PackageWriter writer(path);
  Metadata m;
  m.source_file = "two points on a line";
  m.grid = {2, {0, 0, 0}, 1.0};
  write_metadata(writer, m);
  std::vector<PointRecord> records;
  for (std::uint16_t x : {0, 1}) {
    Point p;
    p.cell = {x, 0, 0};
    records.push_back(encode_point(p));
  }
  writer.add(pkg::SectionKind::lod_points, 2, encode_lod_points(records, 2), {.item_count = 2});
  LookupPagesBuilder builder(2, {4, 4, 4});
  std::vector<std::uint32_t> cells(64, kEmptyCell);
  cells[0] = first_point;
  cells[second_x] = first_point + 1;
  builder.add_page({0, 0, 0}, cells, first_point, 2);
  builder.write(writer);
  writer.commit();
}

}  // namespace

TEST(Verify, AGoodPackagePasses) {
  const auto path = test::scratch_dir() / "sphere.vxp";
  const auto points = test::write_sphere_package(path);
  EXPECT_GT(verify_package(PackageReader(path)), points);
}

TEST(Verify, ALookupCellNamingAPointOfAnotherCellIsFound) {
  const auto path = test::scratch_dir() / "bad.vxp";
  write_package_with_bad_lookup(path, 0, 2);
  try {
    verify_package(PackageReader(path));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("another cell"), std::string::npos) << e.what();
  }
}

TEST(Verify, ALookupIdBeyondThePointCountIsFound) {
  const auto path = test::scratch_dir() / "bad.vxp";
  write_package_with_bad_lookup(path, 6, 1);
  try {
    verify_package(PackageReader(path));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("names point 6 of 2"), std::string::npos) << e.what();
  }
}

// The sample sphere (its points' materials are 0 and 1) with a materials section of `count` materials.
std::filesystem::path sphere_with_materials(std::size_t count) {
  const auto dir = test::scratch_dir();
  test::write_sphere_package(dir / "plain.vxp");
  const auto path = dir / ("materials-" + std::to_string(count) + ".vxp");
  const PackageReader plain(dir / "plain.vxp");
  PackageWriter writer(path);
  writer.copy_from(plain, [](const SectionInfo&) { return true; });
  write_materials(writer, std::vector<MaterialParameters>(count));
  writer.commit();
  return path;
}

TEST(Verify, EveryPointsMaterialMustBeInTheMaterialsSection) {
  EXPECT_NO_THROW(verify_package(PackageReader(sphere_with_materials(2))));
  try {
    verify_package(PackageReader(sphere_with_materials(1)));
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("has material 1, the materials section holds 1"), std::string::npos)
        << e.what();
  }
}

TEST(Inspect, TheSummaryListsTheMaterials) {
  const nlohmann::json summary = inspect_package(PackageReader(sphere_with_materials(2)));
  ASSERT_TRUE(summary.contains("materials"));
  EXPECT_EQ(summary["materials"].size(), 2u);
  EXPECT_EQ(summary["materials"][0]["metallic"], 1.0);
  EXPECT_NE(format_inspection(summary).find("material    : metallic 1, roughness 1"), std::string::npos);
}

TEST(Extract, TheProxyComesOutInSourceCoordinates) {
  const auto dir = test::scratch_dir();
  test::write_sphere_package(dir / "s.vxp");
  for (const char* ext : {".obj", ".ply"}) {
    const auto out = dir / (std::string("proxy") + ext);
    extract_section(PackageReader(dir / "s.vxp"), "proxy", out);
    Mesh mesh;
    ASSERT_TRUE(OpenMesh::IO::read_mesh(mesh, out.string())) << out;
    EXPECT_EQ(mesh.n_faces(), 12u);
    // The proxy cube [-1,1]^3 is the grid cube: corners at (10,20,30) and (18,28,38).
    OpenMesh::Vec3f lo(1e9f, 1e9f, 1e9f), hi(-1e9f, -1e9f, -1e9f);
    for (auto v : mesh.vertices()) {
      lo.minimize(mesh.point(v));
      hi.maximize(mesh.point(v));
    }
    EXPECT_EQ(lo, OpenMesh::Vec3f(10, 20, 30));
    EXPECT_EQ(hi, OpenMesh::Vec3f(18, 28, 38));
  }
}

TEST(Extract, PointsComeOutAsVoxelCentresWithNormalsAndColours) {
  const auto dir = test::scratch_dir();
  test::write_sphere_package(dir / "s.vxp");
  extract_section(PackageReader(dir / "s.vxp"), "points:4", dir / "p.ply");
  Mesh mesh;
  mesh.request_vertex_normals();
  mesh.request_vertex_colors();
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexNormal | OpenMesh::IO::Options::VertexColor;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(mesh, (dir / "p.ply").string(), options));
  const auto points = test::sphere_points(4);
  ASSERT_EQ(mesh.n_vertices(), points.size());
  // Level 4 of a level-5 grid of voxel size 0.25: cells of 0.5, centre of cell c at 10 + 0.5 c + 0.25.
  const auto& c = points[0].cell;
  const auto p = mesh.point(mesh.vertex_handle(0));
  EXPECT_FLOAT_EQ(p[0], 10 + 0.5f * c.x + 0.25f);
  EXPECT_FLOAT_EQ(p[2], 30 + 0.5f * c.z + 0.25f);
  EXPECT_NEAR(
      (mesh.normal(mesh.vertex_handle(0)) - OpenMesh::Vec3f(points[0].normal.x, points[0].normal.y, points[0].normal.z))
          .norm(),
      0.0f, 1e-3f);
  EXPECT_EQ(mesh.color(mesh.vertex_handle(0))[0], points[0].srgba.r);
}

TEST(Extract, MetadataComesOutAsTheJsonItIs) {
  const auto dir = test::scratch_dir();
  test::write_sphere_package(dir / "s.vxp");
  extract_section(PackageReader(dir / "s.vxp"), "metadata", dir / "m.json");
  std::ifstream in(dir / "m.json");
  const auto json = nlohmann::json::parse(in);
  EXPECT_EQ(json["grid"]["finest_level"], 5);
}

TEST(Extract, UnknownSectionsAndMissingLevelsAreClearErrors) {
  const auto dir = test::scratch_dir();
  test::write_sphere_package(dir / "s.vxp");
  const PackageReader reader(dir / "s.vxp");
  EXPECT_THROW(extract_section(reader, "nonsense", dir / "x.ply"), Error);
  EXPECT_THROW(extract_section(reader, "points:9", dir / "x.ply"), Error);
  EXPECT_THROW(extract_section(reader, "points:x", dir / "x.ply"), Error);
  EXPECT_THROW(extract_section(reader, "proxy", dir / "x.stl"), Error);
  EXPECT_FALSE(std::filesystem::exists(dir / "x.ply"));
}
