// The file's own normals (issue 24): glTF NORMAL, OBJ vn (per corner) and PLY nx ny nz arrive in the soup as the
// file gives them (through node transforms: the inverse transpose), and the mesh reference takes them; a file
// without normals leaves the soup without, so the reference welds smooth ones.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include <glm/geometric.hpp>

#include "analytic_meshes.h"
#include "gltf_fixture.h"
#include "test_support.h"
#include "tools/render/reference_mesh.h"

namespace vxp::test {
namespace {

glm::dvec3 normal_of(const TriangleSoup& soup, std::size_t corner) {
  return {soup.normals[corner][0], soup.normals[corner][1], soup.normals[corner][2]};
}

TEST(FileNormals, ObjVertexNormalsArePerCorner) {
  // A tetrahedron-like fan: vertex 1 is shared by three faces, each naming its own vn for it.
  const auto dir = scratch_dir();
  std::ofstream(dir / "faceted.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvn 0 0 -1\nvn 0 -1 0\nvn -1 0 0\n"
                                        "f 1//1 3//1 2//1\nf 1//2 2//2 4//2\nf 1//3 4//3 3//3\n";
  const TriangleSoup soup = import_mesh(dir / "faceted.obj");
  ASSERT_TRUE(soup.has_normals());
  ASSERT_EQ(soup.normals.size(), 9u);
  const glm::dvec3 expected[3] = {{0, 0, -1}, {0, -1, 0}, {-1, 0, 0}};
  for (std::size_t t = 0; t < 3; ++t)
    for (int k = 0; k < 3; ++k) EXPECT_LT(glm::length(normal_of(soup, 3 * t + k) - expected[t]), 1e-6) << t << k;
  // The reference keeps them (MeshObject then draws them rather than welded ones).
  const MeshData mesh = reference_mesh_of(soup);
  ASSERT_EQ(mesh.normals.size(), 9u);
  EXPECT_EQ(mesh.normals[3][1], -1.0f);
}

TEST(FileNormals, ObjVertexNormalsAreNormalized) {
  const auto dir = scratch_dir();
  std::ofstream(dir / "long.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 5\nf 1//1 2//1 3//1\n";
  const TriangleSoup soup = import_mesh(dir / "long.obj");
  ASSERT_TRUE(soup.has_normals());
  EXPECT_NEAR(soup.normals[0][2], 1.0f, 1e-6f);
}

TEST(FileNormals, PlyVertexNormalsAreRead) {
  const auto dir = scratch_dir();
  // Deliberately not the face normal (0, 0, 1): what the file says, not what the geometry says.
  std::ofstream(dir / "n.ply") << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                  "property float z\nproperty float nx\nproperty float ny\nproperty float nz\n"
                                  "element face 2\nproperty list uchar int vertex_indices\nend_header\n"
                                  "0 0 0 0 0.6 0.8\n1 0 0 0.6 0 0.8\n0 1 0 0 0 1\n1 1 0 0 -0.6 0.8\n3 0 1 2\n3 1 3 2\n";
  const TriangleSoup soup = import_mesh(dir / "n.ply");
  ASSERT_TRUE(soup.has_normals());
  const glm::dvec3 by_vertex[4] = {{0, 0.6, 0.8}, {0.6, 0, 0.8}, {0, 0, 1}, {0, -0.6, 0.8}};
  const int corners[6] = {0, 1, 2, 1, 3, 2};
  for (int i = 0; i < 6; ++i) EXPECT_LT(glm::length(normal_of(soup, i) - by_vertex[corners[i]]), 1e-6) << i;
}

TEST(FileNormals, AFileWithoutNormalsHasNone) {
  const auto dir = scratch_dir();
  std::ofstream(dir / "plain.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  EXPECT_FALSE(import_mesh(dir / "plain.obj").has_normals());
  std::ofstream(dir / "plain.ply") << "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  EXPECT_FALSE(import_mesh(dir / "plain.ply").has_normals());
  EXPECT_TRUE(reference_mesh_of(import_mesh(dir / "plain.ply")).normals.empty());
}

TEST(FileNormals, GltfNormalsGoThroughTheNodeTransformAndPrimitivesWithoutThemGetFlatOnes) {
  // Two primitives: one with NORMAL (tilted in x, under a node that scales x by 4: the inverse transpose divides
  // the x component by 4), one without (glTF: flat normals).
  GltfBuilder gltf;
  const int position = gltf.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, 3, "VEC3");
  const int normal = gltf.add_floats({0.6f, 0, 0.8f, 0.6f, 0, 0.8f, 0.6f, 0, 0.8f}, 3, "VEC3");
  gltf.doc["meshes"] = {
      {{"primitives",
        {{{"attributes", {{"POSITION", position}, {"NORMAL", normal}}}}, {{"attributes", {{"POSITION", position}}}}}}}};
  gltf.doc["nodes"] = {{{"mesh", 0}, {"scale", {4.0, 1.0, 1.0}}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  gltf.doc["scene"] = 0;
  const TriangleSoup soup = import_mesh(gltf.write(scratch_dir() / "normals.gltf"));
  ASSERT_EQ(soup.normals.size(), 6u);
  const glm::dvec3 transformed = glm::normalize(glm::dvec3(0.6 / 4, 0, 0.8));
  for (int k = 0; k < 3; ++k) EXPECT_LT(glm::length(normal_of(soup, k) - transformed), 1e-6) << k;
  for (int k = 3; k < 6; ++k) EXPECT_LT(glm::length(normal_of(soup, k) - glm::dvec3(0, 0, 1)), 1e-6) << k;
}

}  // namespace
}  // namespace vxp::test
