#include "reference_mesh.h"

#include "tools/mesh_import/mesh_import.h"

namespace vxp {

MeshData load_reference_mesh(const std::filesystem::path& path) { return reference_mesh_of(import_mesh(path)); }

MeshData reference_mesh_of(const TriangleSoup& soup) {
  MeshData mesh;
  mesh.corners = soup.corners;
  mesh.normals = soup.normals;  // the file's own, where it has them (else MeshObject welds smooth ones)
  mesh.colours.resize(soup.corners.size());
  for (std::size_t t = 0; t < soup.triangle_count(); ++t) {
    const Material& material = soup.materials[static_cast<std::size_t>(soup.material[t])];
    for (int k = 0; k < 3; ++k) {
      std::array<float, 3> colour = material.base_color_factor;
      if (material.texture >= 0 && soup.has_uvs()) {
        const auto& uv = soup.uvs[3 * t + k];
        const auto texel = soup.textures[static_cast<std::size_t>(material.texture)].sample_bilinear(
            uv[0], uv[1], material.wrap_s, material.wrap_t);
        for (int c = 0; c < 3; ++c) colour[c] *= texel[c];
      }
      if (soup.has_colors())  // glTF: base colour = factor x texture x COLOR_0, as the voxelizer takes it
        for (int c = 0; c < 3; ++c) colour[c] *= soup.colors[3 * t + k][c];
      mesh.colours[3 * t + k] = colour;
    }
  }
  return mesh;
}

}  // namespace vxp
