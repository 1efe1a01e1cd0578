// Colour: a textured box (a glTF and a PNG written here) reproduces its checker in the voxels' albedo.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <cmath>
#include <fstream>

#include "analytic_meshes.h"
#include "gltf_fixture.h"
#include "test_support.h"

namespace vxp::test {
namespace {

constexpr int kTexels = 64, kSquares = 8;  // 8x8 squares of 8x8 texels

bool white_at(double u, double v) {
  return (static_cast<int>(std::floor(u * kSquares)) + static_cast<int>(std::floor(v * kSquares))) % 2 == 0;
}

void write_checker_png(const std::filesystem::path& path) {
  std::vector<unsigned char> pixels(kTexels * kTexels * 3);
  for (int y = 0; y < kTexels; ++y)
    for (int x = 0; x < kTexels; ++x) {
      const bool white = ((x / (kTexels / kSquares)) + (y / (kTexels / kSquares))) % 2 == 0;
      for (int c = 0; c < 3; ++c) pixels[(y * kTexels + x) * 3 + c] = white ? 255 : 0;
    }
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path.string(), OIIO::ImageSpec(kTexels, kTexels, 3, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  out->close();
}

// The unit cube's top face (z = 1) as two triangles with u = x, v = y; the other faces untextured-looking
// (uv 0, 0) but with the same material, so only the top face is checked.
std::filesystem::path write_checker_box(const std::filesystem::path& dir) {
  write_checker_png(dir / "checker.png");
  GltfBuilder gltf;
  const TriangleSoup cube = box({0, 0, 0}, {1, 1, 1});
  std::vector<float> positions, uvs;
  for (const auto& c : cube.corners) {
    positions.insert(positions.end(), {float(c[0]), float(c[1]), float(c[2])});
    const bool top = c[2] == 1.0;
    uvs.insert(uvs.end(), {top ? float(c[0]) : 0.0f, top ? float(c[1]) : 0.0f});
  }
  const int position = gltf.add_floats(positions, 3, "VEC3");
  const int uv = gltf.add_floats(uvs, 2, "VEC2");
  gltf.doc["meshes"] = {
      {{"primitives", {{{"attributes", {{"POSITION", position}, {"TEXCOORD_0", uv}}}, {"material", 0}}}}}};
  gltf.doc["materials"] = {
      {{"pbrMetallicRoughness", {{"baseColorFactor", {1.0, 0.5, 0.25, 1.0}}, {"baseColorTexture", {{"index", 0}}}}}}};
  gltf.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
  gltf.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
  gltf.doc["images"] = {{{"uri", "checker.png"}}};
  gltf.doc["nodes"] = {{{"mesh", 0}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  gltf.doc["scene"] = 0;
  return gltf.write(dir / "checker_box.gltf");
}

TEST(Colour, ACheckerTexturedBoxReproducesTheCheckerTimesTheFactorOnItsTopFace) {
  const auto path = write_checker_box(scratch_dir());
  const TriangleSoup soup = import_mesh(path);
  ASSERT_EQ(soup.textures.size(), 1u);
  VoxelizeOptions options;
  options.level = 6;
  const VoxelGridSet grids = voxelize(soup, options, path.string());
  const double s = grids.grid.voxel_size;
  auto albedo = grids.albedo->getConstAccessor();
  std::size_t white = 0, black = 0, wrong = 0;
  for (auto it = grids.surface->cbeginValueOn(); it; ++it) {
    const auto c = it.getCoord();
    const double x = grids.grid.origin[0] + (c.x() + 0.5) * s, y = grids.grid.origin[1] + (c.y() + 0.5) * s;
    const double z = grids.grid.origin[2] + (c.z() + 0.5) * s;
    if (z < 1 - s || x < 2 * s || x > 1 - 2 * s || y < 2 * s || y > 1 - 2 * s) continue;  // top face only
    // Away from the squares' edges (1.5 voxels: the cell's extent plus the bilinear footprint).
    const double fx = x * kSquares - std::floor(x * kSquares), fy = y * kSquares - std::floor(y * kSquares);
    const double margin = 1.5 * s * kSquares;
    if (fx < margin || fx > 1 - margin || fy < margin || fy > 1 - margin) continue;
    const bool expect_white = white_at(x, y);
    const auto a = albedo.getValue(c);
    const openvdb::Vec3f expected = expect_white ? openvdb::Vec3f(1.0f, 0.5f, 0.25f) : openvdb::Vec3f(0.0f);
    if ((a - expected).length() > 1e-3f) ++wrong;
    ++(expect_white ? white : black);
  }
  EXPECT_GT(white, 100u);
  EXPECT_GT(black, 100u);
  EXPECT_EQ(wrong, 0u);
}

TEST(Colour, AnObjMaterialLibraryTextureIsReadAndSampled) {
  const auto dir = scratch_dir();
  write_checker_png(dir / "checker.png");
  std::ofstream(dir / "m.mtl") << "newmtl checker\nKd 1 1 1\nmap_Kd checker.png\n";
  // One quad, the whole texture on it: u = x, v = 1 - y in OBJ (v up), so image row = y.
  std::ofstream(dir / "quad.obj") << "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n"
                                     "vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\nusemtl checker\nf 1/1 2/2 3/3 4/4\n";
  const TriangleSoup soup = import_mesh(dir / "quad.obj");
  ASSERT_EQ(soup.textures.size(), 1u);
  ASSERT_EQ(soup.stats.missing_textures, 0u);
  VoxelizeOptions options;
  options.level = 6;
  const VoxelGridSet grids = voxelize(soup, options, "quad.obj");
  const double s = grids.grid.voxel_size;
  auto albedo = grids.albedo->getConstAccessor();
  std::size_t checked = 0, wrong = 0;
  for (auto it = grids.surface->cbeginValueOn(); it; ++it) {
    const auto c = it.getCoord();
    const double x = grids.grid.origin[0] + (c.x() + 0.5) * s, y = grids.grid.origin[1] + (c.y() + 0.5) * s;
    const double fx = x * kSquares - std::floor(x * kSquares), fy = y * kSquares - std::floor(y * kSquares);
    const double margin = 1.5 * s * kSquares;
    if (x < 0 || x > 1 || y < 0 || y > 1 || fx < margin || fx > 1 - margin || fy < margin || fy > 1 - margin) continue;
    const float expected = white_at(x, y) ? 1.0f : 0.0f;
    if (std::abs(albedo.getValue(c).x() - expected) > 1e-3f) ++wrong;
    ++checked;
  }
  EXPECT_GT(checked, 500u);
  EXPECT_EQ(wrong, 0u);
}

TEST(Colour, MidGreyTexelsAreDecodedFromSrgbToLinear) {
  const auto dir = scratch_dir();
  std::vector<unsigned char> pixels(4 * 4 * 3, 188);  // sRGB 188/255 = linear 0.5029
  auto out = OIIO::ImageOutput::create((dir / "grey.png").string());
  ASSERT_TRUE(out->open((dir / "grey.png").string(), OIIO::ImageSpec(4, 4, 3, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  out->close();
  const Texture texture = read_texture(dir / "grey.png");
  EXPECT_NEAR(texture.sample_bilinear(0.3f, 0.6f, TextureWrap::repeat, TextureWrap::repeat)[0], 0.5029f, 1e-3f);
}

TEST(Colour, WrapModesFoldCoordinatesOutsideTheUnitSquare) {
  Texture texture;
  texture.width = 2;
  texture.height = 1;
  texture.rgb = {0, 0, 0, 1, 1, 1};  // left texel black, right white
  // u = 1.25 is texel centre 0 + ... : repeat -> u 0.25 (left texel centre), mirrored -> 0.75, clamp -> right edge.
  EXPECT_NEAR(texture.sample_bilinear(1.25f, 0.5f, TextureWrap::repeat, TextureWrap::repeat)[0], 0.0f, 1e-6f);
  EXPECT_NEAR(texture.sample_bilinear(1.25f, 0.5f, TextureWrap::mirrored_repeat, TextureWrap::repeat)[0], 1.0f, 1e-6f);
  EXPECT_NEAR(texture.sample_bilinear(1.25f, 0.5f, TextureWrap::clamp_to_edge, TextureWrap::repeat)[0], 1.0f, 1e-6f);
  EXPECT_NEAR(texture.sample_bilinear(-0.75f, 0.5f, TextureWrap::repeat, TextureWrap::repeat)[0], 0.0f, 1e-6f);
}

}  // namespace
}  // namespace vxp::test
