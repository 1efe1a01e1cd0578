// The glTF module (vxp-gltf.so): glTF 2.0 / GLB import (tools/mesh_import/import_gltf.cpp) with tinygltf, Draco and
// stb, 3.7 MiB of libraries that only a .gltf/.glb input needs. The front end's import_mesh() reads OBJ, PLY, STL
// and OFF itself (OpenMesh) and reaches glTF through the forwarder of gltf_forwarding.cpp, which loads this module
// on its first call. The pipeline module links the importer directly.
#pragma once

#include <filesystem>

#include "module_loader.h"
#include "tools/mesh_import/mesh_import.h"

namespace vxp::modules {

struct GltfModule {
  // Bump when a field below changes: a module of another build is refused (module_loader.h).
  static constexpr std::uint32_t kAbi = 3;
  ModuleHeader header;
  TriangleSoup (*import_gltf)(const std::filesystem::path& path, const ImportOptions& options);
};

inline constexpr ModuleSpec kGltfModule{"vxp-gltf.so", "vxp_gltf_module", "glTF and GLB meshes (tinygltf, Draco)",
                                        GltfModule::kAbi, sizeof(GltfModule)};

}  // namespace vxp::modules
