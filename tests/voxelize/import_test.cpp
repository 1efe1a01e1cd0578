// Mesh import: formats read through OpenMesh, and bad input that must end in a clear error naming the file
// and the element (or a counted, documented fallback).
#include <gtest/gtest.h>

#include <fstream>

#include "analytic_meshes.h"
#include "test_support.h"
#include "vxp/formats/error.h"

namespace vxp::test {
namespace {

std::filesystem::path write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

// The message of the vxp::Error(bad_input) that `f` throws; fails the test if it throws nothing or another kind.
template <typename F>
std::string bad_input_message(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error thrown";
  return {};
}

const char* kTetrahedronOff = "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

TEST(Import, ReadsObjPlyStlAndOffOfTheSameTetrahedronAlike) {
  const auto dir = scratch_dir();
  write_text(dir / "t.off", kTetrahedronOff);
  write_text(dir / "t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n");
  write_text(dir / "t.ply",
             "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
             "element face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n"
             "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n");
  write_text(
      dir / "t.stl",
      "solid t\n"
      "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\n"
      "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nendloop\nendfacet\n"
      "facet normal -1 0 0\nouter loop\nvertex 0 0 0\nvertex 0 0 1\nvertex 0 1 0\nendloop\nendfacet\n"
      "facet normal 1 1 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\nendsolid t\n");
  VoxelizeOptions options;
  options.level = 5;
  const VoxelSet reference = voxel_set(voxelize(import_mesh(dir / "t.off"), options, "t.off"));
  EXPECT_GT(reference.size(), 100u);
  for (const char* name : {"t.obj", "t.ply", "t.stl"}) {
    const TriangleSoup soup = import_mesh(dir / name);
    EXPECT_EQ(soup.triangle_count(), 4u) << name;
    EXPECT_EQ(voxel_set(voxelize(soup, options, name)), reference) << name;
  }
}

TEST(Import, SplitsPolygonsIntoTriangleFans) {
  const auto dir = scratch_dir();
  write_text(dir / "quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nf 1 2 3 5 4\n");
  EXPECT_EQ(import_mesh(dir / "quad.obj").triangle_count(), 3u);
}

TEST(Import, NonManifoldAndOpenMeshesAreNormalInput) {
  const auto dir = scratch_dir();
  // Three triangles sharing one edge (non-manifold), and nothing closed.
  write_text(dir / "fin.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nv 0 0 1\nf 1 2 3\nf 1 2 4\nf 1 2 5\n");
  const TriangleSoup soup = import_mesh(dir / "fin.obj");
  EXPECT_EQ(soup.triangle_count(), 3u);
  VoxelizeOptions options;
  options.level = 4;
  EXPECT_GT(voxelize(soup, options, "fin.obj").surface->activeVoxelCount(), 0u);
}

TEST(Import, ObjTextureCoordinatesAreFlippedToTheGltfConvention) {
  const auto dir = scratch_dir();
  write_text(dir / "uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n");
  const TriangleSoup soup = import_mesh(dir / "uv.obj");
  ASSERT_TRUE(soup.has_uvs());
  EXPECT_FLOAT_EQ(soup.uvs[0][1], 1.0f);  // OBJ v = 0 is the bottom of the image
  EXPECT_FLOAT_EQ(soup.uvs[2][1], 0.0f);
}

TEST(BadInput, AMeshWithoutFacesIsAnErrorNamingTheFile) {
  const auto dir = scratch_dir();
  const auto path = write_text(dir / "empty.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  const std::string message = bad_input_message([&] { import_mesh(path); });
  EXPECT_NE(message.find("empty.obj"), std::string::npos) << message;
  EXPECT_NE(message.find("no triangles"), std::string::npos) << message;
}

TEST(BadInput, AFileThatDoesNotParseIsAnError) {
  const auto dir = scratch_dir();
  const auto path = write_text(dir / "garbage.ply", "ply\nformat nonsense 9\nend_header\n");
  const std::string message = bad_input_message([&] { import_mesh(path); });
  EXPECT_NE(message.find("garbage.ply"), std::string::npos) << message;
}

TEST(BadInput, AnOffFaceIndexOutOfRangeNamesTheFaceAndTheIndex) {
  const auto dir = scratch_dir();
  const auto path = write_text(dir / "bad.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n3 0 1 900\n");
  const std::string message = bad_input_message([&] { import_mesh(path); });
  EXPECT_NE(message.find("bad.off: face 1: vertex index 900 out of range (mesh has 4 vertices)"), std::string::npos)
      << message;
}

TEST(BadInput, AnObjFaceIndexOutOfRangeIsReportedOneBasedAsWritten) {
  const auto dir = scratch_dir();
  const auto path = write_text(dir / "bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nf 1 2 900\n");
  const std::string message = bad_input_message([&] { import_mesh(path); });
  EXPECT_NE(message.find("bad.obj: face 2: vertex index 900 out of range (mesh has 3 vertices"), std::string::npos)
      << message;
}

TEST(BadInput, NonFiniteCoordinatesInABinaryPlyAreSkippedAndCounted) {
  const auto dir = scratch_dir();
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  const float vertices[4][3] = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {NAN, 0, 1}};
  bytes.append(reinterpret_cast<const char*>(vertices), sizeof(vertices));
  const std::int32_t faces[2][3] = {{0, 1, 2}, {1, 2, 3}};
  for (const auto& face : faces) {
    bytes.push_back(3);
    bytes.append(reinterpret_cast<const char*>(face), sizeof(face));
  }
  const auto path = write_text(dir / "nan.ply", bytes);
  const TriangleSoup soup = import_mesh(path);
  ASSERT_EQ(soup.triangle_count(), 2u);
  VoxelizeOptions options;
  options.level = 4;
  VoxelizeStats stats;
  const VoxelGridSet grids = voxelize(soup, options, path.string(), &stats);
  EXPECT_EQ(stats.skipped_non_finite, 1u);
  EXPECT_GT(grids.surface->activeVoxelCount(), 0u);
}

TEST(BadInput, OnlyNonFiniteTrianglesIsAnError) {
  TriangleSoup soup = box({0, 0, 0}, {1, 1, 1});
  for (auto& c : soup.corners) c[0] = NAN;
  VoxelizeOptions options;
  options.level = 4;
  const std::string message = bad_input_message([&] { voxelize(soup, options, "nan.obj"); });
  EXPECT_NE(message.find("nan.obj"), std::string::npos) << message;
}

TEST(BadInput, AMissingObjTextureFallsBackToTheMaterialColourWithACountedWarning) {
  const auto dir = scratch_dir();
  write_text(dir / "m.mtl", "newmtl red\nKd 1 0 0\nmap_Kd missing.png\n");
  const auto path = write_text(
      dir / "tex.obj", "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl red\nf 1/1 2/2 3/3\n");
  const TriangleSoup soup = import_mesh(path);
  EXPECT_EQ(soup.stats.missing_textures, 1u);
  ASSERT_FALSE(soup.warnings.empty());
  EXPECT_NE(soup.warnings[0].find("missing.png"), std::string::npos) << soup.warnings[0];
  VoxelizeOptions options;
  options.level = 4;
  const VoxelGridSet grids = voxelize(soup, options, path.string());
  const auto albedo = grids.albedo->getConstAccessor().getValue(grids.surface->cbeginValueOn().getCoord());
  EXPECT_FLOAT_EQ(albedo.x(), 1.0f);
  EXPECT_FLOAT_EQ(albedo.y(), 0.0f);
}

TEST(BadInput, AMissingTextureNamedOnTheCommandLineIsAnError) {
  const auto dir = scratch_dir();
  const auto path = write_text(dir / "t.off", kTetrahedronOff);
  ImportOptions options;
  options.texture = dir / "nowhere.png";
  const std::string message = bad_input_message([&] { import_mesh(path, options); });
  EXPECT_NE(message.find("nowhere.png"), std::string::npos) << message;
}

TEST(BadInput, AnUnknownExtensionIsAnError) {
  const auto dir = scratch_dir();
  const auto path = write_text(dir / "mesh.xyz", "1 2 3\n");
  EXPECT_NE(bad_input_message([&] { import_mesh(path); }).find("unknown mesh format"), std::string::npos);
}

}  // namespace
}  // namespace vxp::test
