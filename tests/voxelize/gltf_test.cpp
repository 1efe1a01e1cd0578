// glTF input: node transforms, primitive modes, Draco-compressed primitives, and malformed files.
#include <gtest/gtest.h>

#include <cmath>

#include "analytic_meshes.h"
#include "gltf_fixture.h"
#include "test_support.h"
#include "vxp/formats/error.h"

namespace vxp::test {
namespace {

const std::filesystem::path kAssimp = VXP_ASSIMP_GLTF2;

#define SKIP_WITHOUT(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << (path) << " is absent (Debian package assimp-testmodels)"

// One triangle (0,0,0) (1,0,0) (0,1,0), instanced by node 1 (translation) and node 3 (matrix parent, TRS child).
std::filesystem::path write_instanced(const std::filesystem::path& dir, int mode = 4) {
  GltfBuilder gltf;
  const int position = gltf.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0}, 3, "VEC3");
  const int indices =
      gltf.add_indices(mode == 4 ? std::vector<std::uint32_t>{0, 1, 2} : std::vector<std::uint32_t>{0, 1, 2, 3});
  gltf.doc["meshes"] = {
      {{"primitives", {{{"attributes", {{"POSITION", position}}}, {"indices", indices}, {"mode", mode}}}}}};
  // Node 2: matrix = translate (0, 0, 5) (column-major); its child node 3: rotate 90 degrees about z, scale 2.
  const double h = std::sqrt(0.5);
  gltf.doc["nodes"] = {{{"children", {1, 2}}},
                       {{"mesh", 0}, {"translation", {10, 0, 0}}},
                       {{"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 5, 1}}, {"children", {3}}},
                       {{"mesh", 0}, {"rotation", {0, 0, h, h}}, {"scale", {2, 2, 2}}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  gltf.doc["scene"] = 0;
  return gltf.write(dir / "instanced.gltf");
}

void expect_corner(const TriangleSoup& soup, std::size_t i, double x, double y, double z) {
  EXPECT_NEAR(soup.corners[i][0], x, 1e-12) << "corner " << i;
  EXPECT_NEAR(soup.corners[i][1], y, 1e-12) << "corner " << i;
  EXPECT_NEAR(soup.corners[i][2], z, 1e-12) << "corner " << i;
}

TEST(Gltf, AMeshInstancedByTwoNodesAppearsTwiceWithEachNodesTransform) {
  const TriangleSoup soup = import_mesh(write_instanced(scratch_dir()));
  ASSERT_EQ(soup.triangle_count(), 2u);
  expect_corner(soup, 0, 10, 0, 0);  // node 1: translation
  expect_corner(soup, 1, 11, 0, 0);
  expect_corner(soup, 2, 10, 1, 0);
  expect_corner(soup, 3, 0, 0, 5);  // node 2 matrix * node 3 (R_z(90) * S(2)): (1,0,0) -> (0,2,0), (0,1,0) -> (-2,0,0)
  expect_corner(soup, 4, 0, 2, 5);
  expect_corner(soup, 5, -2, 0, 5);
}

TEST(Gltf, TriangleStripsAndFansAreConvertedToTriangles) {
  EXPECT_EQ(import_mesh(write_instanced(scratch_dir(), 5)).triangle_count(), 4u);  // 4 indices: 2 per instance
  EXPECT_EQ(import_mesh(write_instanced(scratch_dir(), 6)).triangle_count(), 4u);
}

TEST(Gltf, PointAndLinePrimitivesAreSkippedWithACountedWarning) {
  const auto dir = scratch_dir();
  write_instanced(dir);
  // Add a points primitive to the mesh.
  GltfBuilder gltf;
  const int position = gltf.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, 3, "VEC3");
  gltf.doc["meshes"] = {{{"primitives",
                          {{{"attributes", {{"POSITION", position}}}, {"mode", 4}},
                           {{"attributes", {{"POSITION", position}}}, {"mode", 0}},
                           {{"attributes", {{"POSITION", position}}}, {"mode", 1}}}}}};
  gltf.doc["nodes"] = {{{"mesh", 0}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  const TriangleSoup soup = import_mesh(gltf.write(dir / "mixed.gltf"));
  EXPECT_EQ(soup.triangle_count(), 1u);
  EXPECT_EQ(soup.stats.non_triangle_primitives, 2u);
}

TEST(Gltf, DracoCompressedEngineGivesTheSameVoxelsAsItsUncompressedTwinUpToQuantization) {
  const auto draco = kAssimp / "draco/2CylinderEngine.gltf";
  const auto plain = kAssimp / "2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  SKIP_WITHOUT(draco);
  SKIP_WITHOUT(plain);
  const TriangleSoup a = import_mesh(draco), b = import_mesh(plain);
  ASSERT_GT(a.triangle_count(), 50000u);
  ASSERT_GT(b.triangle_count(), 50000u);
  VoxelizeOptions options;
  options.level = 6;
  // The same grid for both (the compressed positions are quantized, so the bounds differ by a hair).
  options.grid = padded_bounding_grid(b, 6, "twin");
  const VoxelSet va = voxel_set(voxelize(a, options, "draco")), vb = voxel_set(voxelize(b, options, "plain"));
  // Draco quantizes positions (a lossy step of about 1e-4 of the bounds here), so a voxel that the surface only
  // grazes may flip: allow under 0.1% of voxels to differ, each next to a voxel of the other set.
  auto differing = [](const VoxelSet& from, const VoxelSet& to) {
    std::size_t count = 0;
    for (const auto& [x, y, z] : from) {
      if (to.count({x, y, z})) continue;
      ++count;
      bool adjacent = false;
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) adjacent |= to.count({x + dx, y + dy, z + dz}) > 0;
      EXPECT_TRUE(adjacent) << x << " " << y << " " << z;
    }
    return count;
  };
  EXPECT_LT(differing(va, vb), va.size() / 1000);
  EXPECT_LT(differing(vb, va), vb.size() / 1000);
}

TEST(Gltf, BoxTexturedAsGltfGlbAndEmbeddedGivesIdenticalVoxelsAndSamplerDependentColours) {
  const auto dir = kAssimp;
  SKIP_WITHOUT(dir / "BoxTextured-glTF/BoxTextured.gltf");
  VoxelizeOptions options;
  options.level = 5;
  auto colours = [&](const std::filesystem::path& p) {
    const TriangleSoup soup = import_mesh(p);
    EXPECT_EQ(soup.stats.missing_textures, 0u) << p;
    const VoxelGridSet grids = voxelize(soup, options, p.string());
    std::vector<std::pair<openvdb::Coord, openvdb::Vec3f>> out;
    auto albedo = grids.albedo->getConstAccessor();
    for (auto it = grids.surface->cbeginValueOn(); it; ++it)
      out.emplace_back(it.getCoord(), albedo.getValue(it.getCoord()));
    return out;
  };
  const auto reference = colours(dir / "BoxTextured-glTF/BoxTextured.gltf");
  ASSERT_GT(reference.size(), 100u);
  // The GLB and the embedded variant share one sampler (repeat) and give the same colours; the external variant's
  // sampler mirrors and clamps, so only its voxels are the same.
  const auto embedded = colours(dir / "BoxTextured-glTF-Embedded/BoxTextured.gltf");
  const auto binary = colours(dir / "BoxTextured-glTF-Binary/BoxTextured.glb");
  EXPECT_TRUE(binary == embedded);
  ASSERT_EQ(embedded.size(), reference.size());
  for (std::size_t i = 0; i < embedded.size(); ++i) ASSERT_EQ(embedded[i].first, reference[i].first);
}

std::string bad_input_message(const std::filesystem::path& path) {
  try {
    import_mesh(path);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::bad_input) << e.what();
    return e.what();
  }
  ADD_FAILURE() << path << ": no error";
  return {};
}

TEST(Gltf, AnIndexOutOfRangeNamesTheMeshPrimitiveAndIndex) {
  const auto path = kAssimp / "IndexOutOfRange/IndexOutOfRange.gltf";
  SKIP_WITHOUT(path);
  const std::string message = bad_input_message(path);
  EXPECT_NE(message.find("IndexOutOfRange.gltf: mesh 0 primitive 0: index"), std::string::npos) << message;
  EXPECT_NE(message.find("out of range"), std::string::npos) << message;
}

TEST(Gltf, AMissingBufferFileIsAnErrorNamingTheFile) {
  const auto path = kAssimp / "MissingBin/BoxTextured.gltf";
  SKIP_WITHOUT(path);
  EXPECT_NE(bad_input_message(path).find("BoxTextured.gltf"), std::string::npos);
}

TEST(Gltf, ACycleInTheNodeHierarchyIsAnError) {
  const auto path = kAssimp / "RecursiveNodes/RecursiveNodes.gltf";
  SKIP_WITHOUT(path);
  EXPECT_NE(bad_input_message(path).find("RecursiveNodes.gltf"), std::string::npos);
}

TEST(Gltf, AMissingImageFallsBackToTheFactorWithACountedWarning) {
  const auto dir = scratch_dir();
  GltfBuilder gltf;
  const int position = gltf.add_floats({0, 0, 0, 1, 0, 0, 0, 1, 0}, 3, "VEC3");
  const int uv = gltf.add_floats({0, 0, 1, 0, 0, 1}, 2, "VEC2");
  gltf.doc["meshes"] = {
      {{"primitives", {{{"attributes", {{"POSITION", position}, {"TEXCOORD_0", uv}}}, {"material", 0}}}}}};
  gltf.doc["materials"] = {
      {{"pbrMetallicRoughness", {{"baseColorFactor", {0.2, 0.4, 0.6, 1.0}}, {"baseColorTexture", {{"index", 0}}}}}}};
  gltf.doc["textures"] = {{{"source", 0}}};
  gltf.doc["images"] = {{{"uri", "not-there.png"}}};
  gltf.doc["nodes"] = {{{"mesh", 0}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  const TriangleSoup soup = import_mesh(gltf.write(dir / "missing_image.gltf"));
  EXPECT_EQ(soup.stats.missing_textures, 1u);
  VoxelizeOptions options;
  options.level = 4;
  const VoxelGridSet grids = voxelize(soup, options, "missing_image.gltf");
  const auto a = grids.albedo->getConstAccessor().getValue(grids.surface->cbeginValueOn().getCoord());
  EXPECT_NEAR(a.x(), 0.2f, 1e-6f);
  EXPECT_NEAR(a.z(), 0.6f, 1e-6f);
}

}  // namespace
}  // namespace vxp::test
