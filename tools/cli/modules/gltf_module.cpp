// vxp-gltf.so's entry point: the table of the glTF importer (gltf_module_api.h), linked from tools/mesh_import with
// tinygltf and Draco; its base-colour textures go through the image module's forwarders.
#include "gltf_module_api.h"
#include "tools/mesh_import/import_internal.h"

extern "C" __attribute__((visibility("default"))) const vxp::modules::ModuleHeader* vxp_gltf_module() {
  using vxp::modules::GltfModule;
  static const GltfModule table{{GltfModule::kAbi, sizeof(GltfModule)}, &vxp::detail::import_gltf};
  return &table.header;
}
