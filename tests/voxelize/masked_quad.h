// The checkerboard-masked quad of the alpha tests (issue 24), written as a glTF file with an RGBA PNG: a unit quad
// z = 0, [0, 1]^2, u = x, v = y (image row = y), whose base-colour texture is 4x4 squares of 16x16 texels, opaque
// where cut_out() is false. Shared by the voxelizer's tests (alpha_mask_test.cpp) and the mesh reference's
// (tests/render/alpha_mask_render_test.cpp).
#pragma once

#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include <filesystem>
#include <string>
#include <vector>

#include "gltf_fixture.h"

namespace vxp::test {

inline constexpr int kTexels = 64, kSquares = 4;  // 4x4 squares of 16x16 texels

inline bool cut_out(int square_x, int square_y) { return (square_x + square_y) % 2 == 1; }

// Opaque squares alpha 255, cut-out squares alpha `cut_alpha`; colour white.
inline void write_checker_rgba(const std::filesystem::path& path, unsigned char cut_alpha) {
  std::vector<unsigned char> pixels(kTexels * kTexels * 4);
  for (int y = 0; y < kTexels; ++y)
    for (int x = 0; x < kTexels; ++x) {
      unsigned char* p = &pixels[(y * kTexels + x) * 4];
      p[0] = p[1] = p[2] = 255;
      p[3] = cut_out(x / (kTexels / kSquares), y / (kTexels / kSquares)) ? cut_alpha : 255;
    }
  auto out = OIIO::ImageOutput::create(path.string());
  ASSERT_TRUE(out);
  ASSERT_TRUE(out->open(path.string(), OIIO::ImageSpec(kTexels, kTexels, 4, OIIO::TypeDesc::UINT8)));
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::UINT8, pixels.data()));
  out->close();
}

// The quad z = 0, [0, 1]^2, u = x, v = y (image row = y), with the checker as its base-colour texture.
inline std::filesystem::path write_masked_quad(const std::filesystem::path& dir, const std::string& name,
                                               const std::string& alpha_mode, double cutoff, unsigned char cut_alpha) {
  write_checker_rgba(dir / (name + ".png"), cut_alpha);
  GltfBuilder gltf;
  const int position = gltf.add_floats({0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0}, 3, "VEC3");
  const int uv = gltf.add_floats({0, 0, 1, 0, 1, 1, 0, 1}, 2, "VEC2");
  const int indices = gltf.add_indices({0, 1, 2, 0, 2, 3});
  gltf.doc["meshes"] = {
      {{"primitives",
        {{{"attributes", {{"POSITION", position}, {"TEXCOORD_0", uv}}}, {"indices", indices}, {"material", 0}}}}}};
  nlohmann::json material = {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}},
                             {"alphaMode", alpha_mode},
                             {"doubleSided", true}};
  if (cutoff >= 0) material["alphaCutoff"] = cutoff;
  gltf.doc["materials"] = {material};
  gltf.doc["textures"] = {{{"source", 0}, {"sampler", 0}}};
  gltf.doc["samplers"] = {{{"wrapS", 33071}, {"wrapT", 33071}}};
  gltf.doc["images"] = {{{"uri", name + ".png"}}};
  gltf.doc["nodes"] = {{{"mesh", 0}}};
  gltf.doc["scenes"] = {{{"nodes", {0}}}};
  gltf.doc["scene"] = 0;
  return gltf.write(dir / (name + ".gltf"));
}

}  // namespace vxp::test
