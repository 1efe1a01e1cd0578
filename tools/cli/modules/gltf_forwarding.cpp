// import_mesh()'s glTF reader as the front end sees it: loads vxp-gltf.so on the first .gltf/.glb and forwards
// there (gltf_module_api.h). Linked as an object ahead of tools/mesh_import, so that the linker never takes
// import_gltf.o, and with it tinygltf and Draco, into the program.
#include "gltf_module_api.h"
#include "tools/mesh_import/import_internal.h"

namespace vxp::detail {

TriangleSoup import_gltf(const std::filesystem::path& path, const ImportOptions& options) {
  const auto& module = reinterpret_cast<const modules::GltfModule&>(modules::load_module(modules::kGltfModule));
  return module.import_gltf(path, options);
}

}  // namespace vxp::detail
