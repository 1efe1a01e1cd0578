// A PLY file checked before OpenMesh reads it: OpenMesh's PLY reader trusts what the file says (it loops forever
// on some headers, and pushes as many corners as a face's count claims), so the header and the body are walked
// here first, reading each value where OpenMesh 9's reader will. The walk reads the file into memory once more
// (about as long as OpenMesh's own parse).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "tools/mesh_import/file_problem.h"

namespace vxp::detail {

// Nothing for a PLY file OpenMesh reads as the file means it (or a file that is not PLY: OpenMesh refuses it).
// With `contents`, also what the same walk learns that OpenMesh does not give (see PlyContents).
struct PlyContents {
  // The vertex colours (OpenMesh 9 keeps 8 bits of a colour and reads a ushort colour modulo 256): one linear
  // RGBA per vertex in file order where the vertex element has red, green and blue, else none. uchar and ushort
  // values (and other integer types, taken as 0..255) are sRGB-encoded and decoded here; float and double values
  // are linear. Alpha is linear, 1 where the file has none.
  std::vector<std::array<float, 4>> colours;
  std::uint64_t edges = 0;  // the count of the `edge` element (lines, which OpenMesh skips)
};
std::optional<FileProblem> ply_problem(const std::filesystem::path& path, PlyContents* contents = nullptr);

}  // namespace vxp::detail
