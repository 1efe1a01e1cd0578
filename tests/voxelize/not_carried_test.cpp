// Everything not carried is said (issue 24): a glTF with a normal map, an occlusion map, a metallic-roughness and an
// emissive texture, unknown extensions, a skin, morph targets, a points and a lines primitive, and OBJ and PLY files
// with lines and points, converted by `vxp convert` as a user runs it: each kind is one warning on stderr and one
// entry of `--json`'s `warnings`, and a file with none of them converts without a warning.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "analytic_meshes.h"
#include "gltf_fixture.h"
#include "test_support.h"

namespace vxp::test {
namespace {

struct Run {
  int exit_code;
  std::string out, err;
};

Run run_vxp(const std::string& arguments, const std::filesystem::path& dir) {
  const auto err_path = dir / "stderr.txt";
  const std::string command = std::string(VXP_BINARY) + " " + arguments + " 2>" + err_path.string();
  FILE* pipe = popen(command.c_str(), "r");
  std::string out;
  std::array<char, 4096> buffer;
  while (std::size_t n = fread(buffer.data(), 1, buffer.size(), pipe)) out.append(buffer.data(), n);
  const int status = pclose(pipe);
  std::stringstream err;
  err << std::ifstream(err_path).rdbuf();
  return {WEXITSTATUS(status), out, err.str()};
}

std::vector<std::string> warning_lines(const std::string& err) {
  std::vector<std::string> lines;
  std::istringstream in(err);
  for (std::string line; std::getline(in, line);)
    if (line.rfind("vxp: warning: ", 0) == 0) lines.push_back(line);
  return lines;
}

std::size_t count_containing(const std::vector<std::string>& lines, const std::string& what) {
  std::size_t n = 0;
  for (const auto& line : lines) n += line.find(what) != std::string::npos;
  return n;
}

// Converts `mesh` twice (plain and --json) and returns the warnings of each.
std::pair<std::vector<std::string>, std::vector<std::string>> convert_warnings(const std::filesystem::path& mesh) {
  const auto dir = mesh.parent_path();
  const std::string package = (dir / (mesh.stem().string() + ".vxp")).string();
  const Run plain = run_vxp("convert " + mesh.string() + " -o " + package + " --level 4", dir);
  EXPECT_EQ(plain.exit_code, 0) << plain.err;
  const Run json = run_vxp("convert --json " + mesh.string() + " -o " + package + " --level 4", dir);
  EXPECT_EQ(json.exit_code, 0) << json.err;
  std::vector<std::string> reported;
  const auto report = nlohmann::json::parse(json.out, nullptr, false);
  EXPECT_FALSE(report.is_discarded()) << json.out;
  if (!report.is_discarded())
    for (const auto& w : report["warnings"]) reported.push_back(w.get<std::string>());
  return {warning_lines(plain.err), reported};
}

void write_png(const std::filesystem::path& path) {
  const std::vector<unsigned char> pixels(2 * 2 * 3, 200);
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path.string(), OIIO::ImageSpec(2, 2, 3, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  out->close();
}

// A box with all the glTF content the package does not carry.
std::filesystem::path write_everything_gltf(const std::filesystem::path& dir) {
  write_png(dir / "map.png");
  GltfBuilder gltf;
  const TriangleSoup cube = box({0, 0, 0}, {1, 1, 1});
  std::vector<float> positions, uvs, offsets;
  for (const auto& c : cube.corners) {
    positions.insert(positions.end(), {float(c[0]), float(c[1]), float(c[2])});
    uvs.insert(uvs.end(), {float(c[0]), float(c[1])});
    offsets.insert(offsets.end(), {0.0f, 0.0f, 0.1f});
  }
  const int position = gltf.add_floats(positions, 3, "VEC3");
  const int uv = gltf.add_floats(uvs, 2, "VEC2");
  const int target = gltf.add_floats(offsets, 3, "VEC3");
  const int joints = gltf.add_floats(std::vector<float>(cube.corners.size() * 4, 0.0f), 4, "VEC4");
  const int weights = gltf.add_floats(
      [&] {
        std::vector<float> w;
        for (std::size_t i = 0; i < cube.corners.size(); ++i) w.insert(w.end(), {1, 0, 0, 0});
        return w;
      }(),
      4, "VEC4");
  const int few = gltf.add_floats({0, 0, 0, 1, 1, 1, 0, 1, 0}, 3, "VEC3");
  gltf.doc["meshes"] = {
      {{"primitives",
        {{{"attributes", {{"POSITION", position}, {"TEXCOORD_0", uv}, {"JOINTS_0", joints}, {"WEIGHTS_0", weights}}},
          {"material", 0},
          {"targets", {{{"POSITION", target}}}}},
         {{"attributes", {{"POSITION", few}}}, {"mode", 0}},    // points
         {{"attributes", {{"POSITION", few}}}, {"mode", 1}}}},  // lines
       {"weights", {0.5}}}};
  gltf.doc["materials"] = {{{"pbrMetallicRoughness",
                             {{"baseColorFactor", {0.8, 0.8, 0.8, 1.0}}, {"metallicRoughnessTexture", {{"index", 0}}}}},
                            {"emissiveTexture", {{"index", 0}}},
                            {"normalTexture", {{"index", 0}}},
                            {"occlusionTexture", {{"index", 0}}},
                            {"extensions", {{"KHR_materials_clearcoat", {{"clearcoatFactor", 1.0}}}}}}};
  gltf.doc["extensionsUsed"] = {"KHR_materials_clearcoat", "VXP_TEST_made_up"};
  gltf.doc["textures"] = {{{"source", 0}}};
  gltf.doc["images"] = {{{"uri", "map.png"}}};
  gltf.doc["nodes"] = {{{"mesh", 0}, {"skin", 0}}, {{"name", "joint"}}};
  gltf.doc["skins"] = {{{"joints", {1}}}};
  gltf.doc["scenes"] = {{{"nodes", {0, 1}}}};
  gltf.doc["scene"] = 0;
  return gltf.write(dir / "everything.gltf");
}

TEST(NotCarried, EachKindOfGltfContentIsOneWarningInConvertsOutputAndItsJson) {
  const auto [printed, reported] = convert_warnings(write_everything_gltf(scratch_dir()));
  for (const std::string kind :
       {"point primitive", "line primitive", "normal map", "occlusion map", "skin", "morph targets",
        "extensions not carried", "metallic-roughness texture", "emissive texture"}) {
    EXPECT_EQ(count_containing(printed, kind), 1u) << kind;
    EXPECT_EQ(count_containing(reported, kind), 1u) << kind;
  }
  EXPECT_EQ(count_containing(reported, "KHR_materials_clearcoat, VXP_TEST_made_up"), 1u);
  EXPECT_EQ(count_containing(reported, "bind pose"), 1u);
  EXPECT_EQ(printed.size(), reported.size());
  for (const auto& w : reported) std::printf("[ warning  ] %s\n", w.c_str());
}

TEST(NotCarried, ObjLinesAndPointsAndPlyEdgesAreSaid) {
  const auto dir = scratch_dir();
  std::ofstream(dir / "lines.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nl 1 4\nl 2 4\np 4\n";
  const auto [printed, reported] = convert_warnings(dir / "lines.obj");
  EXPECT_EQ(count_containing(printed, "2 lines skipped"), 1u);
  EXPECT_EQ(count_containing(reported, "2 lines skipped"), 1u);
  EXPECT_EQ(count_containing(reported, "1 point statement skipped"), 1u);
  std::ofstream(dir / "edges.ply") << "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
                                      "property float z\nelement face 1\nproperty list uchar int vertex_indices\n"
                                      "element edge 2\nproperty int vertex1\nproperty int vertex2\nend_header\n"
                                      "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n0 3\n1 3\n";
  const auto [ply_printed, ply_reported] = convert_warnings(dir / "edges.ply");
  EXPECT_EQ(count_containing(ply_printed, "2 lines skipped"), 1u);
  EXPECT_EQ(count_containing(ply_reported, "2 lines skipped"), 1u);
}

TEST(NotCarried, ObjMaterialBumpMapsAndTransparencyAreSaid) {
  const auto dir = scratch_dir();
  std::ofstream(dir / "m.mtl") << "newmtl bumpy\nKd 1 1 1\nmap_Bump bump.png\nnewmtl normal\nnorm n.png\n"
                                  "newmtl glass\nKd 1 1 1\nd 0.5\nnewmtl solid\nKd 1 0 0\nd 1\n";
  std::ofstream(dir / "m.obj") << "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nusemtl bumpy\nf 1 3 2\n"
                                  "usemtl normal\nf 1 2 4\nusemtl glass\nf 1 4 3\nusemtl solid\nf 2 3 4\n";
  const auto [printed, reported] = convert_warnings(dir / "m.obj");
  EXPECT_EQ(count_containing(printed, "2 materials have bump or normal maps"), 1u);
  EXPECT_EQ(count_containing(reported, "2 materials have bump or normal maps"), 1u);
  EXPECT_EQ(count_containing(printed, "1 material is transparent"), 1u);
  EXPECT_EQ(count_containing(reported, "1 material is transparent"), 1u);
}

TEST(NotCarried, AFileWithNothingDroppedConvertsWithoutAWarning) {
  const auto dir = scratch_dir();
  std::ofstream(dir / "plain.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
  const auto [printed, reported] = convert_warnings(dir / "plain.obj");
  EXPECT_TRUE(printed.empty());
  EXPECT_TRUE(reported.empty());
}

}  // namespace
}  // namespace vxp::test
