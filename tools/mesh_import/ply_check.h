// A PLY file checked before OpenMesh reads it: OpenMesh's PLY reader trusts what the file says (it loops forever
// on some headers, and pushes as many corners as a face's count claims), so the header and the body are walked
// here first, reading each value where OpenMesh 9's reader will. The walk reads the file into memory once more
// (about as long as OpenMesh's own parse).
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "tools/mesh_import/file_problem.h"

namespace vxp::detail {

// Nothing for a PLY file OpenMesh reads as the file means it (or a file that is not PLY: OpenMesh refuses it).
std::optional<FileProblem> ply_problem(const std::filesystem::path& path);

}  // namespace vxp::detail
