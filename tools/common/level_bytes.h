// What each level of a package holds, from a table of contents alone (no section is read): per level its voxels
// (lod_points' items), pages (page_directory's items), the stored bytes of each section and those bytes per voxel.
// `vxp inspect` shows it for any package, `vxp convert` for the one it just wrote (from the writer's TOC).
#pragma once

#include <span>

#include <nlohmann/json.hpp>

#include "vxp/formats/package_reader.h"

namespace vxp {

// [{"level", "voxels", "pages", "sections": {kind: bytes}, "bytes_per_voxel": {kind: bytes, "total"}}, ...] in
// ascending level order. Sections of no level, and textures (whose level field is a texture index), are left out;
// a kind this build does not know is named "unknown(N)".
nlohmann::json level_bytes(std::span<const SectionInfo> sections);

}  // namespace vxp
