#include "reference_mesh.h"

#include <algorithm>

#include "tools/mesh_import/mesh_import.h"

namespace vxp {

namespace {

TextureWrapMode wrap_mode(TextureWrap wrap) {
  if (wrap == TextureWrap::clamp_to_edge) return TextureWrapMode::clamp_to_edge;
  if (wrap == TextureWrap::mirrored_repeat) return TextureWrapMode::mirrored_repeat;
  return TextureWrapMode::repeat;
}

// What material `m` samples per fragment: its base-colour texture where the mesh has uvs to sample it at (as the
// voxelizer samples it per part), and its alpha cutoff where it is MASK (BLEND came in as MASK at 0.5); nothing for a
// material with neither.
std::optional<MeshTexturing> texturing_of(const TriangleSoup& soup, const Material& material) {
  const bool textured = material.texture >= 0 && soup.has_uvs();
  if (!textured && material.alpha_mode != AlphaMode::mask) return std::nullopt;
  MeshTexturing t;
  t.alpha_cutoff = material.alpha_mode == AlphaMode::mask ? material.alpha_cutoff : -1.0f;
  t.wrap_s = wrap_mode(material.wrap_s);
  t.wrap_t = wrap_mode(material.wrap_t);
  if (textured) {
    const Texture& texture = soup.textures[static_cast<std::size_t>(material.texture)];
    t.width = texture.width;
    t.height = texture.height;
    const std::size_t texels = std::size_t(texture.width) * texture.height;
    t.rgba.resize(texels * 4);
    for (std::size_t i = 0; i < texels; ++i) {
      for (int c = 0; c < 3; ++c) t.rgba[4 * i + c] = texture.rgb[3 * i + c];
      t.rgba[4 * i + 3] = texture.alpha.empty() ? 1.0f : texture.alpha[i];
    }
  }
  return t;
}

}  // namespace

MeshData load_reference_mesh(const std::filesystem::path& path) { return reference_mesh_of(import_mesh(path)); }

MeshData reference_mesh_of(const TriangleSoup& soup) {
  MeshData mesh;
  mesh.corners = soup.corners;
  mesh.normals = soup.normals;               // the file's own, where it has them (else MeshObject welds smooth ones)
  mesh.materials = package_materials(soup);  // what the package's materials section holds: shaded the same way
  bool any_texturing = false;
  std::vector<std::optional<MeshTexturing>> texturing(soup.materials.size());
  for (std::size_t m = 0; m < soup.materials.size(); ++m) {
    texturing[m] = texturing_of(soup, soup.materials[m]);
    any_texturing |= texturing[m].has_value();
  }
  if (any_texturing) {
    mesh.texturing = std::move(texturing);
    if (soup.has_uvs()) mesh.uvs = soup.uvs;
  }
  if (!mesh.materials.empty() || any_texturing) {
    mesh.material.resize(soup.triangle_count(), 0);
    for (std::size_t t = 0; t < soup.material.size(); ++t)
      mesh.material[t] = static_cast<std::uint16_t>(std::clamp(soup.material[t], 0, 65535));
  }
  // Per corner: base colour factor x COLOR_0 (glTF: x the texture, which the fragment samples), and the alpha factor.
  mesh.colours.resize(soup.corners.size());
  if (any_texturing) mesh.alphas.resize(soup.corners.size());
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    const Material& material = soup.materials[soup.material.empty() ? 0 : static_cast<std::size_t>(soup.material[t])];
    for (int k = 0; k < 3; ++k) {
      std::array<float, 3> colour = material.base_color_factor;
      float alpha = material.base_alpha;
      if (soup.has_colors()) {
        for (int c = 0; c < 3; ++c) colour[c] *= soup.colors[3 * t + k][c];
        alpha *= soup.colors[3 * t + k][3];
      }
      mesh.colours[3 * t + k] = colour;
      if (any_texturing) mesh.alphas[3 * t + k] = alpha;
    }
  }
  return mesh;
}

}  // namespace vxp
