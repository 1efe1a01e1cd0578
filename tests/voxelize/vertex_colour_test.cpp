// Vertex colours (issue 24): a sphere whose vertex colours are a known function of position, written here as PLY
// (uchar, ushort and float; RGB and RGBA; binary and ASCII), OBJ (v x y z r g b) and glTF (COLOR_0 as float VEC3,
// normalized ubyte VEC4 and normalized ushort VEC4, alone and with a base colour factor and texture), voxelized:
// every voxel's albedo is compared with the function at the voxel's centre. The mean error per channel must be
// below 0.03 (the bound); the function changes by about 0.01 across a voxel at level 6, so the bound is
// far from what a correct import gives and far below what a white or unmultiplied one gives (0.3 or more).
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <draco/compression/encode.h>
#include <draco/mesh/triangle_soup_mesh_builder.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>

#include "analytic_meshes.h"
#include "gltf_fixture.h"
#include "test_support.h"
#include "tools/render/reference_mesh.h"
#include "vxp/formats/error.h"

namespace vxp::test {
namespace {

// The colour at a point of the unit sphere, linear RGB in [0.1, 0.9]; not linear in position (g and b), so that
// an importer that interpolated the wrong corners or read the channels in the wrong order is seen.
glm::dvec3 colour_at(const glm::dvec3& p) {
  return {0.5 + 0.4 * p.x, 0.5 + 0.4 * std::sin(2.0 * p.y), 0.5 + 0.4 * p.z * p.x};
}
double alpha_at(const glm::dvec3& p) { return 0.75 + 0.2 * p.y; }

double linear_to_srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }

// The icosphere with its corners shared: positions and triangles by index.
struct IndexedSphere {
  std::vector<glm::dvec3> positions;
  std::vector<std::uint32_t> indices;
};

IndexedSphere indexed_sphere() {
  const TriangleSoup soup = icosphere({0, 0, 0}, 1.0, 4);
  IndexedSphere sphere;
  std::map<std::array<double, 3>, std::uint32_t> index_of;
  for (const auto& c : soup.corners) {
    auto [it, added] = index_of.emplace(c, static_cast<std::uint32_t>(sphere.positions.size()));
    if (added) sphere.positions.push_back({c[0], c[1], c[2]});
    sphere.indices.push_back(it->second);
  }
  return sphere;
}

// A binary little-endian or ASCII PLY file, colour channels of `type` (uchar, ushort or float).
std::filesystem::path write_ply(const std::filesystem::path& path, const std::string& type, bool with_alpha,
                                bool ascii) {
  const IndexedSphere sphere = indexed_sphere();
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat " << (ascii ? "ascii" : "binary_little_endian") << " 1.0\nelement vertex "
      << sphere.positions.size() << "\nproperty float x\nproperty float y\nproperty float z\n";
  for (const char* name : {"red", "green", "blue", "alpha"})
    if (with_alpha || std::strcmp(name, "alpha") != 0) out << "property " << type << " " << name << "\n";
  out << "element face " << sphere.indices.size() / 3 << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const glm::dvec3& p : sphere.positions) {
    const glm::dvec3 c = colour_at(p);
    const double channels[4] = {c.x, c.y, c.z, alpha_at(p)};
    const float xyz[3] = {float(p.x), float(p.y), float(p.z)};
    if (ascii)
      out << xyz[0] << " " << xyz[1] << " " << xyz[2];
    else
      out.write(reinterpret_cast<const char*>(xyz), sizeof xyz);
    for (int k = 0; k < (with_alpha ? 4 : 3); ++k) {
      // Integer colours are sRGB-encoded (as 8- and 16-bit images are); alpha and float colours are linear.
      const double value = type == "float" || k == 3 ? channels[k] : linear_to_srgb(channels[k]);
      if (type == "uchar") {
        const auto v = static_cast<std::uint8_t>(std::lround(value * 255));
        if (ascii)
          out << " " << int(v);
        else
          out.put(static_cast<char>(v));
      } else if (type == "ushort") {
        const auto v = static_cast<std::uint16_t>(std::lround(value * 65535));
        if (ascii)
          out << " " << v;
        else
          out.write(reinterpret_cast<const char*>(&v), 2);
      } else {
        const float v = static_cast<float>(value);
        if (ascii)
          out << " " << v;
        else
          out.write(reinterpret_cast<const char*>(&v), 4);
      }
    }
    if (ascii) out << "\n";
  }
  for (std::size_t t = 0; t < sphere.indices.size(); t += 3) {
    const std::int32_t face[3] = {std::int32_t(sphere.indices[t]), std::int32_t(sphere.indices[t + 1]),
                                  std::int32_t(sphere.indices[t + 2])};
    if (ascii) {
      out << "3 " << face[0] << " " << face[1] << " " << face[2] << "\n";
    } else {
      out.put(3);
      out.write(reinterpret_cast<const char*>(face), sizeof face);
    }
  }
  return path;
}

// OBJ `v x y z r g b`, colours as 0..1 floats (linear, like Kd) or, with `bytes`, as 0..255 sRGB integers.
std::filesystem::path write_obj(const std::filesystem::path& path, bool bytes) {
  const IndexedSphere sphere = indexed_sphere();
  std::ofstream out(path);
  out.precision(9);
  for (const glm::dvec3& p : sphere.positions) {
    const glm::dvec3 c = colour_at(p);
    out << "v " << p.x << " " << p.y << " " << p.z;
    for (int k = 0; k < 3; ++k)
      if (bytes)
        out << " " << std::lround(linear_to_srgb(c[k]) * 255);
      else
        out << " " << c[k];
    out << "\n";
  }
  for (std::size_t t = 0; t < sphere.indices.size(); t += 3)
    out << "f " << sphere.indices[t] + 1 << " " << sphere.indices[t + 1] + 1 << " " << sphere.indices[t + 2] + 1
        << "\n";
  return path;
}

// Appends raw bytes as a buffer view and an accessor of `component_type` (normalized where it is an integer).
int add_accessor(GltfBuilder& gltf, const std::vector<unsigned char>& bytes, int component_type, std::size_t count,
                 const char* type) {
  while (gltf.bin.size() % 4) gltf.bin.push_back(0);
  const std::size_t offset = gltf.bin.size();
  gltf.bin.insert(gltf.bin.end(), bytes.begin(), bytes.end());
  gltf.doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", offset}, {"byteLength", bytes.size()}});
  nlohmann::json accessor = {{"bufferView", gltf.doc["bufferViews"].size() - 1},
                             {"componentType", component_type},
                             {"count", count},
                             {"type", type}};
  if (component_type != 5126) accessor["normalized"] = true;
  gltf.doc["accessors"].push_back(accessor);
  return static_cast<int>(gltf.doc["accessors"].size()) - 1;
}

// A uniform 2x2 RGBA texture of sRGB value `srgb` (8 bits).
void write_uniform_png(const std::filesystem::path& path, const std::array<unsigned char, 3>& srgb) {
  std::vector<unsigned char> pixels;
  for (int i = 0; i < 4; ++i) pixels.insert(pixels.end(), {srgb[0], srgb[1], srgb[2], 255});
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path.string(), OIIO::ImageSpec(2, 2, 4, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  out->close();
}

// glTF with COLOR_0 of `component_type` (5126 float, 5121 ubyte, 5123 ushort) and `components` (3 or 4); with
// `factor` (and `texture`), a material multiplying it.
std::filesystem::path write_gltf(const std::filesystem::path& path, int component_type, int components,
                                 const glm::dvec3* factor = nullptr, const std::string& texture = "") {
  const IndexedSphere sphere = indexed_sphere();
  GltfBuilder gltf;
  std::vector<float> positions, uvs;
  std::vector<unsigned char> colours;
  for (const glm::dvec3& p : sphere.positions) {
    positions.insert(positions.end(), {float(p.x), float(p.y), float(p.z)});
    uvs.insert(uvs.end(), {0.5f, 0.5f});
    const glm::dvec3 c = colour_at(p);
    const double channels[4] = {c.x, c.y, c.z, alpha_at(p)};
    for (int k = 0; k < components; ++k) {  // glTF COLOR_0 is linear in every type
      if (component_type == 5126) {
        const float v = static_cast<float>(channels[k]);
        colours.insert(colours.end(), reinterpret_cast<const unsigned char*>(&v),
                       reinterpret_cast<const unsigned char*>(&v) + 4);
      } else if (component_type == 5123) {
        const auto v = static_cast<std::uint16_t>(std::lround(channels[k] * 65535));
        colours.insert(colours.end(), reinterpret_cast<const unsigned char*>(&v),
                       reinterpret_cast<const unsigned char*>(&v) + 2);
      } else {
        colours.push_back(static_cast<unsigned char>(std::lround(channels[k] * 255)));
      }
    }
    // Each element starts on a 4-byte boundary (glTF 3.6.2.4): a ubyte VEC3 takes 4 bytes with a stride of 4;
    // a ushort VEC3 8. Pad and give the view its stride.
    while (colours.size() % 4) colours.push_back(0);
  }
  const int position = gltf.add_floats(positions, 3, "VEC3");
  const int uv = gltf.add_floats(uvs, 2, "VEC2");
  const int colour =
      add_accessor(gltf, colours, component_type, sphere.positions.size(), components == 3 ? "VEC3" : "VEC4");
  const std::size_t element = (component_type == 5126 ? 4 : component_type == 5123 ? 2 : 1) * components;
  if (element % 4) gltf.doc["bufferViews"].back()["byteStride"] = element + 4 - element % 4;
  const int indices = gltf.add_indices(sphere.indices);
  nlohmann::json primitive = {{"attributes", {{"POSITION", position}, {"COLOR_0", colour}, {"TEXCOORD_0", uv}}},
                              {"indices", indices}};
  if (factor) {
    nlohmann::json pbr = {{"baseColorFactor", {factor->x, factor->y, factor->z, 1.0}}};
    if (!texture.empty()) {
      pbr["baseColorTexture"] = {{"index", 0}};
      gltf.doc["textures"] = {{{"source", 0}}};
      gltf.doc["images"] = {{{"uri", texture}}};
    }
    gltf.doc["materials"] = {{{"pbrMetallicRoughness", pbr}}};
    primitive["material"] = 0;
  }
  gltf.doc["meshes"] = {{{"primitives", {primitive}}}};
  gltf.doc["nodes"] = {{{"mesh", 0}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  gltf.doc["scene"] = 0;
  return gltf.write(path);
}

// The sphere as a KHR_draco_mesh_compression primitive: POSITION (float) and COLOR_0 (normalized ubyte RGBA) in
// one Draco stream, encoded here with Draco's own encoder.
std::filesystem::path write_draco_gltf(const std::filesystem::path& path) {
  const IndexedSphere sphere = indexed_sphere();
  const std::size_t faces = sphere.indices.size() / 3;
  draco::TriangleSoupMeshBuilder builder;
  builder.Start(static_cast<int>(faces));
  const int position = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const int colour = builder.AddAttribute(draco::GeometryAttribute::COLOR, 4, draco::DT_UINT8, true);
  for (std::size_t f = 0; f < faces; ++f) {
    float xyz[3][3];
    std::uint8_t rgba[3][4];
    for (int k = 0; k < 3; ++k) {
      const glm::dvec3& p = sphere.positions[sphere.indices[3 * f + k]];
      const glm::dvec3 c = colour_at(p);
      const double channels[4] = {c.x, c.y, c.z, alpha_at(p)};
      for (int a = 0; a < 3; ++a) xyz[k][a] = static_cast<float>(p[a]);
      for (int a = 0; a < 4; ++a) rgba[k][a] = static_cast<std::uint8_t>(std::lround(channels[a] * 255));
    }
    builder.SetAttributeValuesForFace(position, draco::FaceIndex(static_cast<std::uint32_t>(f)), xyz[0], xyz[1],
                                      xyz[2]);
    builder.SetAttributeValuesForFace(colour, draco::FaceIndex(static_cast<std::uint32_t>(f)), rgba[0], rgba[1],
                                      rgba[2]);
  }
  const std::unique_ptr<draco::Mesh> mesh = builder.Finalize();
  EXPECT_TRUE(mesh);
  draco::Encoder encoder;
  draco::EncoderBuffer buffer;
  EXPECT_TRUE(encoder.EncodeMeshToBuffer(*mesh, &buffer).ok());
  GltfBuilder gltf;
  gltf.bin.assign(buffer.data(), buffer.data() + buffer.size());
  gltf.doc["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", buffer.size()}}};
  gltf.doc["accessors"] = {
      {{"componentType", 5126},
       {"count", mesh->num_points()},
       {"type", "VEC3"},
       {"min", {-1, -1, -1}},
       {"max", {1, 1, 1}}},
      {{"componentType", 5121}, {"normalized", true}, {"count", mesh->num_points()}, {"type", "VEC4"}},
      {{"componentType", 5125}, {"count", mesh->num_faces() * 3}, {"type", "SCALAR"}}};
  gltf.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  gltf.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  gltf.doc["meshes"] = {{{"primitives",
                          {{{"attributes", {{"POSITION", 0}, {"COLOR_0", 1}}},
                            {"indices", 2},
                            {"extensions",
                             {{"KHR_draco_mesh_compression",
                               {{"bufferView", 0},
                                {"attributes",
                                 {{"POSITION", mesh->attribute(position)->unique_id()},
                                  {"COLOR_0", mesh->attribute(colour)->unique_id()}}}}}}}}}}}};
  gltf.doc["nodes"] = {{{"mesh", 0}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  gltf.doc["scene"] = 0;
  return gltf.write(path);
}

struct ColourError {
  glm::dvec3 mean{0}, max{0};
  std::size_t voxels = 0;
};

// Voxelizes the file at level 6 and compares each voxel's albedo with `scale` * colour_at(voxel centre, projected
// onto the sphere: the centre of a surface voxel lies up to 0.87 voxel off the surface).
ColourError colour_error(const std::filesystem::path& path, const glm::dvec3& scale = glm::dvec3(1)) {
  const TriangleSoup soup = import_mesh(path);
  EXPECT_TRUE(soup.has_colors()) << path;
  VoxelizeOptions options;
  options.level = 6;
  const VoxelGridSet grids = voxelize(soup, options, path.string());
  const double s = grids.grid.voxel_size;
  auto albedo = grids.albedo->getConstAccessor();
  ColourError e;
  for (auto it = grids.surface->cbeginValueOn(); it; ++it) {
    const auto c = it.getCoord();
    const glm::dvec3 centre(grids.grid.origin[0] + (c.x() + 0.5) * s, grids.grid.origin[1] + (c.y() + 0.5) * s,
                            grids.grid.origin[2] + (c.z() + 0.5) * s);
    const glm::dvec3 expected = scale * colour_at(glm::normalize(centre));
    const auto a = albedo.getValue(c);
    const glm::dvec3 error = glm::abs(glm::dvec3(a.x(), a.y(), a.z()) - expected);
    e.mean += error;
    e.max = glm::max(e.max, error);
    ++e.voxels;
  }
  if (e.voxels) e.mean /= static_cast<double>(e.voxels);
  std::printf("[ measure  ] %s: %zu voxels, mean |error| (%.4f, %.4f, %.4f), max (%.4f, %.4f, %.4f)\n",
              path.filename().c_str(), e.voxels, e.mean.x, e.mean.y, e.mean.z, e.max.x, e.max.y, e.max.z);
  return e;
}

void expect_close(const ColourError& e) {
  EXPECT_GT(e.voxels, 10000u);
  for (int c = 0; c < 3; ++c) {
    EXPECT_LT(e.mean[c], 0.03) << "channel " << c;
    EXPECT_LT(e.max[c], 0.1) << "channel " << c;
  }
}

TEST(VertexColour, PlyUcharUshortAndFloatRgbAndRgbaBinaryAndAsciiReproduceTheFunction) {
  const auto dir = scratch_dir();
  for (const std::string type : {"uchar", "ushort", "float"})
    for (const bool alpha : {false, true})
      for (const bool ascii : {false, true}) {
        SCOPED_TRACE(type + (alpha ? " RGBA" : " RGB") + (ascii ? " ascii" : " binary"));
        const auto path =
            write_ply(dir / (type + (alpha ? "_rgba" : "_rgb") + (ascii ? "_ascii" : "") + ".ply"), type, alpha, ascii);
        expect_close(colour_error(path));
      }
}

TEST(VertexColour, PlyAlphaIsReadLinearly) {
  const auto path = write_ply(scratch_dir() / "alpha.ply", "ushort", true, false);
  const TriangleSoup soup = import_mesh(path);
  ASSERT_TRUE(soup.has_colors());
  for (std::size_t i = 0; i < soup.corners.size(); ++i) {
    const glm::dvec3 p(soup.corners[i][0], soup.corners[i][1], soup.corners[i][2]);
    ASSERT_NEAR(soup.colors[i][3], alpha_at(p), 1e-4) << i;
    ASSERT_NEAR(soup.colors[i][1], colour_at(p).y, 1e-4) << i;  // ushort: 16 bits survive
  }
}

TEST(VertexColour, APlyHeaderClaimingBillionsOfColouredVerticesIsBadInputNotAnAllocation) {
  // The colours are read on ply_check's walk: its header count must not size anything before the values are read.
  const auto dir = scratch_dir();
  for (const char* format : {"ascii", "binary_little_endian"}) {
    SCOPED_TRACE(format);
    std::ofstream(dir / "huge.ply", std::ios::binary)
        << "ply\nformat " << format << " 1.0\nelement vertex 4000000000\nproperty float x\nproperty float y\n"
        << "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nelement face 1\n"
        << "property list uchar int vertex_indices\nend_header\n0 0 0 1 2 3\n";
    try {
      import_mesh(dir / "huge.ply");
      ADD_FAILURE() << "accepted";
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::bad_input) << e.what();
      EXPECT_NE(std::string(e.what()).find("vertex"), std::string::npos) << e.what();
    }
  }
}

TEST(VertexColour, ObjVertexLinesWithColoursReproduceTheFunction) {
  const auto dir = scratch_dir();
  expect_close(colour_error(write_obj(dir / "sphere.obj", false)));
  const auto bytes = write_obj(dir / "sphere_bytes.obj", true);
  const TriangleSoup soup = import_mesh(bytes);
  bool said = false;
  for (const auto& w : soup.warnings) said |= w.find("0..255") != std::string::npos;
  EXPECT_TRUE(said) << "colours above 1 are read as bytes, and that is said";
  expect_close(colour_error(bytes));
}

TEST(VertexColour, GltfColor0FloatUbyteAndUshortVec3AndVec4ReproduceTheFunction) {
  const auto dir = scratch_dir();
  for (const int type : {5126, 5121, 5123})
    for (const int components : {3, 4}) {
      SCOPED_TRACE(std::to_string(type) + " x " + std::to_string(components));
      expect_close(colour_error(write_gltf(
          dir / ("sphere_" + std::to_string(type) + "_" + std::to_string(components) + ".gltf"), type, components)));
    }
}

TEST(VertexColour, GltfDracoCompressedColor0ReproducesTheFunction) {
  const auto path = write_draco_gltf(scratch_dir() / "draco.gltf");
  const TriangleSoup soup = import_mesh(path);
  ASSERT_TRUE(soup.has_colors());
  for (std::size_t i = 0; i < soup.corners.size(); ++i) {  // alpha too (8 bits)
    const glm::dvec3 p(soup.corners[i][0], soup.corners[i][1], soup.corners[i][2]);
    ASSERT_NEAR(soup.colors[i][3], alpha_at(p), 0.5 / 255 + 1e-6) << i;
  }
  expect_close(colour_error(path));
}

TEST(VertexColour, GltfColor0IsMultipliedByTheBaseColourFactorAndTexture) {
  const auto dir = scratch_dir();
  const glm::dvec3 factor(1.0, 0.6, 0.8);
  expect_close(colour_error(write_gltf(dir / "factor.gltf", 5126, 3, &factor), factor));
  // sRGB 188 is linear 0.5029; 255 is 1; 128 is 0.2159.
  write_uniform_png(dir / "tint.png", {188, 255, 128});
  const glm::dvec3 texel(0.5029, 1.0, 0.2159);
  expect_close(colour_error(write_gltf(dir / "textured.gltf", 5121, 4, &factor, "tint.png"), factor * texel));
}

TEST(VertexColour, TheMeshReferenceColoursItsCornersTheSameWay) {
  const auto dir = scratch_dir();
  const glm::dvec3 factor(1.0, 0.6, 0.8);
  const TriangleSoup soup = import_mesh(write_gltf(dir / "reference.gltf", 5126, 4, &factor));
  const MeshData mesh = reference_mesh_of(soup);
  ASSERT_EQ(mesh.colours.size(), soup.corners.size());
  for (std::size_t i = 0; i < soup.corners.size(); ++i) {
    const glm::dvec3 expected =
        factor * colour_at(glm::dvec3(soup.corners[i][0], soup.corners[i][1], soup.corners[i][2]));
    for (int c = 0; c < 3; ++c)
      ASSERT_NEAR(mesh.colours[i][c], expected[c], 1e-5) << "corner " << i << " channel " << c;
  }
}

TEST(VertexColour, AMeshWithoutVertexColoursStaysUniform) {
  // The colour channel costs nothing where there are none: the albedo grid is a uniform background.
  const auto dir = scratch_dir();
  std::ofstream(dir / "plain.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";
  const TriangleSoup soup = import_mesh(dir / "plain.obj");
  EXPECT_FALSE(soup.has_colors());
  VoxelizeOptions options;
  options.level = 5;
  const VoxelGridSet grids = voxelize(soup, options, "plain.obj");
  EXPECT_EQ(grids.albedo->activeVoxelCount(), 0u);
}

}  // namespace
}  // namespace vxp::test
