// The format readers behind import_mesh(); one file each.
#pragma once

#include "tools/mesh_import/mesh_import.h"

namespace vxp::detail {

TriangleSoup import_openmesh(const std::filesystem::path& path, const ImportOptions& options);
TriangleSoup import_gltf(const std::filesystem::path& path, const ImportOptions& options);

}  // namespace vxp::detail
