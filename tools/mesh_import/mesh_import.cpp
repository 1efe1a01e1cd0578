// import_mesh(): picks the reader by extension, applies --texture, and rejects a mesh without triangles.
#include <algorithm>

#include "tools/mesh_import/import_internal.h"
#include "vxp/formats/error.h"

namespace vxp {

TriangleSoup import_mesh(const std::filesystem::path& path, const ImportOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw_bad_input(path, "", "no such file");
  std::string extension = path.extension().string();
  std::transform(extension.begin(), extension.end(), extension.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  TriangleSoup soup;
  if (extension == ".gltf" || extension == ".glb")
    soup = detail::import_gltf(path, options);
  else if (extension == ".obj" || extension == ".ply" || extension == ".stl" || extension == ".off")
    soup = detail::import_openmesh(path, options);
  else
    throw_bad_input(path, "", "unknown mesh format '" + extension + "' (expected .obj .ply .stl .off .gltf .glb)");

  if (soup.triangle_count() == 0) throw_bad_input(path, "", "the mesh has no triangles");

  if (!options.texture.empty()) {
    soup.textures.push_back(read_texture(options.texture));  // named explicitly: unreadable is an error
    const int texture = static_cast<int>(soup.textures.size()) - 1;
    int applied = 0;
    for (auto& material : soup.materials)
      if (material.texture < 0) {
        material.texture = texture;
        ++applied;
      }
    if (!soup.has_uvs())
      soup.warnings.push_back(path.string() +
                              ": --texture given but the mesh has no texture coordinates; it samples uv (0, 0)");
    if (applied == 0) soup.warnings.push_back("--texture: every material already has a texture; not applied");
  }
  return soup;
}

std::vector<MaterialParameters> package_materials(const TriangleSoup& soup) {
  std::vector<MaterialParameters> out;
  if (std::none_of(soup.materials.begin(), soup.materials.end(),
                   [](const Material& m) { return m.metallic_roughness; }))
    return out;
  for (const Material& m : soup.materials) {
    MaterialParameters p;
    p.name = m.name;
    p.base_color_factor = {m.base_color_factor[0], m.base_color_factor[1], m.base_color_factor[2], m.base_alpha};
    for (float& c : p.base_color_factor) c = std::clamp(c, 0.0f, 1.0f);
    p.metallic = m.metallic;
    p.roughness = m.roughness;
    p.emissive = m.emissive;
    out.push_back(p);
  }
  return out;
}

}  // namespace vxp
